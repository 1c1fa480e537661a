name: thrust_table_dev_zero
include: ../../../scenarios/verification/mav_open_loop.yaml
vehicle:
  payload_kg: 0.0
  initial_mass_kg: 227.0
  stages:
    - name: engine
      inert_kg: 0.0
      isp_s: 328.6
      thrust_n: 5300.0
      thrust_table: /dev/zero
