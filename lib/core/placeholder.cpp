// keeps trajopt_lib non-empty until the first real source lands
