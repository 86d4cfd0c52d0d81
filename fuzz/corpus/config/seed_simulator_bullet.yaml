# Simulator `bullet`: a Bullet 3 humanoid upper body (btMultiBody: torso 2 joints, head 2 joints with two
# eye cameras, right arm 7 joints + hand rotation + a two-finger parallel gripper, left arm 4 joints) seated at
# a table with a light cup, and an interactor that puts a toppled cup back. Position control through joint
# motors, gravity, joint limits. World frame: metres, z up, x east, y north (away from the robot), table top
# at z = 0.70. One control step = one action = move_substeps physics steps of 1/physics_hz s.
plugin: bullet
# The knobs both worlds share (cup, interactor, tray, table, eyes, left_hand, background) have the
# same names, meanings and units in configs/simulator/grid.yaml; the rest are this world's own.
seat_height: 0.75              # height of the robot's pelvis (its seat), metres; the table top is at 0.70
trunk_pitch_deg: 0.0           # torso pitch held in fixed gaze, degrees (negative leans forward over the table)
trunk_yaw_deg: 0.0             # torso yaw held in fixed gaze, degrees (positive turns left, towards x < 0)
physics_hz: 240                # physics steps per simulated second (1/240 s steps)
move_substeps: 16              # physics steps per control step (every action); a move interpolates the joint
                               # targets from one roadmap node to the next over move_substeps - settle_substeps
settle_substeps: 2             # last physics steps of a control step that hold the final targets (arm at rest)
hand_substeps: 10              # physics steps over which the fingers' targets ramp open or closed
gravity: 9.81                  # m/s^2, along -z
solver_iterations: 10          # Bullet constraint solver iterations per physics step
motor_gain: 1.0                # position gain of the joint motors (fraction of the position error corrected
                               # per physics step), in (0, 1]
effort_scale: 1.0              # multiplies every arm/torso/head motor's torque limit (20-200 N m)
inertia_floor: 0.003           # minimum principal inertia of a robot link, kg m^2 (keeps the motor rows of
                               # the light wrist links well conditioned)
joint_limits: true             # hard joint-limit constraints in Bullet besides the motors
left_arm: kinematic            # kinematic: the left arm (it touches nothing) follows its joint targets exactly; dynamic: driven by motors
hand_height: 0.125             # height of the palm's lower face above the table at every roadmap node, metres
grip_yaw_deg: 45.0             # world yaw of the fingers' closing axis (45 degrees keeps the fingers clear of
                               # a cup in a neighbouring cell)
finger_friction: 1.0           # Bullet friction of the fingers
grasp: true                    # fix the cup to the palm when both fingers touch it (see README)
grasp_contact_distance: 0.002  # a finger touches the cup when a contact point is closer than this, metres
grasp_stable_substeps: 2       # physics steps in a row with both fingers touching before the grasp is made
grasp_max_tilt_deg: 30.0       # only a cup tilted less than this can be grasped, degrees
grasp_hold: as_touched         # as_touched: the cup is held at the pose the fingers found it in and dropped
                               # from cup.lift on release; upright: held upright and set down upright
                               # (repeated grasps then do not walk the cup away)
release_home: false            # with grasp_hold: upright, a cup released in the home cell is set on its home spot
background: 0.55               # gray level of empty pixels (as the table)
cup:
  home: [2, 2]                 # the grid cell the cup's home lies under [x, y]
  home_jitter: 0.002           # the cup is placed within +-jitter of its home (x and y), at reset and by the
                               # interactor, from the seeded stream; metres
  radius: 0.03                 # metres (the fingers close on 0.02-0.04)
  height: 0.10                 # metres
  lift: 0.015                  # a grasped cup is lifted this far above where it stood, metres
  mass: 0.05                   # kg
  friction: 1.0                # Bullet friction of the cup (combined by product with the table's)
  rolling_friction: 0.02       # rolling friction of the cup: a lying cup stops instead of rolling away
  spinning_friction: 0.002     # spinning friction of the cup
  damping: 0.3                 # linear and angular damping of the cup, 1/s
  topple_deg: 60.0             # tilt (cup axis from vertical) beyond which the cup counts as toppled, degrees
  shade: 0.95                  # gray level of the cup under full light (stands out from the table)
interactor:
  enabled: true                # the interactor puts a toppled cup back at home
  delay: [100, 300]            # uniform random delay [min, max] after a topple before it may act, control steps
  hand_cells: null             # it acts only while the hand is in these cells [x_min, y_min, x_max, y_max];
                               # null: the half of the grid away from the cup's home ([5, 0, 9, 4] for the
                               # home (2, 2)); it waits while a closed hand is in the home cell
  returns: displaced           # displaced: it puts back a toppled cup and a standing cup more than
                               # return_radii from its home (pushed without toppling, or put down elsewhere),
                               # which would otherwise stand off its spot and read as toppled; toppled: only a toppled cup
  return_radii: 0.5            # with returns: displaced, a standing cup farther than this many cup radii is displaced
  reach_steps: 4               # control steps its arm takes to reach the lying cup
  carry_steps: 4               # control steps it carries the cup to its home
  retract_steps: 4             # control steps its arm takes to withdraw (it is in the scene until then)
  shade: 0.75                  # gray level of the interactor's arm and hand
tray:
  cell: null                   # [x, y]: a thin tray lies on the table under this cell (not the home cell or
                               # a neighbour of it); a cup released there with grasp_hold: upright stands on
                               # it (cup_on_tray) and the interactor brings it home after its delay. null: none
  size: [0.08, 0.08, 0.01]     # the tray's full extents [x, y, thickness], metres
  shade: 0.7                   # gray level of the tray
table:
  friction: 1.2                # Bullet friction of the table top and the floor
  shade: 0.55                  # gray level of the table: near the arm's shades, so the arm adds little pixel
                               # variance and the white cup the most (pipeline README)
eyes:
  gaze: fixed                  # fixed: torso and head hold a pose that looks at gaze_point, the view does not
                               # move with the arm (docs/stand-in-world.md); follow_pose: torso and head joints
                               # come from the roadmap's postures, so the view moves with every pose
  gaze_point: null             # the point on the table the head looks at [x, y, z], metres; null: 3 cm east
                               # of the cup's home cell on the table ([0.07, 0.32, 0.70] for the home (2, 2)),
                               # so the view follows a moved cup and the arm is out of view when the hand is east
  baseline: 0.068              # distance between the two eye cameras, metres
  fov_y_deg: 30.0              # vertical field of view written into the scene's cameras, degrees (narrow,
                               # so the cup is large in view and the arm mostly out of it; pipeline README)
left_hand:
  radius: 0.1                  # radius of the region the roadmap keeps the left hand in, metres
