# MAV drag: reference area of Trinidad et al. 2012 (Petrovic-LS Table 6.1) and the C_D(Mach) curve
# of Whitehead (2004) as used by Petrovic-T (Fig. 7.10, Table 7.5): piecewise linear
# through these breakpoints, constant outside (0.2 below Mach 0.5, 0.3 above Mach 4). docs/model.md §5.
aerodynamics:
  reference_area_m2: 0.091
  cd_mach:            # [mach, cd]
    - [0.5, 0.2]
    - [1.0, 0.4]
    - [1.3, 0.57]
    - [2.5, 0.4]
    - [4.0, 0.3]
