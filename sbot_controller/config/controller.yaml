# The controller parameters of the source (Table 3.3; docs/design.md#parameters), SI units.
# Use: controller --ros-args -r __ns:=/sbot_0 --params-file controller.yaml -p seed:=1
/**:
  ros__parameters:
    strategy: moving  # static | aligning | moving
    p_expl_to_chain: 0.01  # per control step (condition 1)
    p_chain_to_expl: 0.01  # per control step (condition 2)
    r_sbot: 0.059  # [m]
    d_camera: 0.5  # [m]
    d_chain: 0.4  # [m]
    d_expl: 0.15  # [m]
    d_lost: 0.1  # [m]
    d_merge: 0.03  # [m] gap between the bodies
    v_max: 0.075  # [m/s]
    t_control: 0.1  # [s]
    g_ad: 5.0
    g_mp: 1.0
    g_mp_moving: 0.7  # moving strategy, last member (eq. 3.10)
    g_ac: 1.0
    g_al: 1.0
    g_merge: 1.0
    t_orphan: 20.0  # [s] not in the source: a member without its predecessor this long leaves
    sensor_timeout: 1.0  # [s] stop the wheels when no scan arrived for this long
