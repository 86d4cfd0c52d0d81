# Simulator `grid`: the fast kinematic world. A hand jumps between the cells of the cols x rows pose grid;
# a cup stands in one cell, topples when the hand moves into that cell, is grasped by Hand-close there;
# an interactor puts a toppled cup back at home after a random delay, only while the hand is out of a
# region, and its arm is in the scene while it acts. No physics. World frame: metres, z up, x east,
# y north (away from the robot), table top at z = 0. One control step = one action.
plugin: grid
# The knobs both worlds share (cup, interactor, tray, table, eyes, left_hand, background) have the
# same names, meanings and units in configs/simulator/bullet.yaml; the rest are this world's own.
cols: 10                     # grid cells along x (west -> east)
rows: 5                      # grid cells along y (south -> north)
cell_size: [0.06, 0.06]      # cell spacing [dx, dy], metres
grid_origin: [-0.27, 0.18, 0.07]  # hand (palm centre) target of cell (0, 0), metres; the grid is centred on x = 0
control_period_s: 0.125      # simulated seconds per control step (SceneView::time)
background: 0.2              # gray level of empty pixels (the wall behind the table)
light_direction: [-0.3, -0.2, -1.0]  # direction the light travels (need not be unit length)
cup:
  home: [2, 2]               # the cup's home cell [x, y]; the interactor puts it back here
  radius: 0.03               # metres
  height: 0.10               # metres
  shade: 0.9                 # gray level under full light
  topple_probability: 1.0    # chance that the hand moving into the upright cup's cell topples it
  topple_direction: west     # where a toppled cup lies: north|east|south|west (repeatable), or push (the
                             # direction of the hand's move; failed grasps and releases then fall north)
  safe_approach: none        # none, or the side (north|east|south|west) from which an OPEN hand may enter
                             # the cup's cell without toppling it (a way in for grasping); any: every side,
                             # so only a closed hand topples it (the bullet world's rule)
  grasp_probability: 0.8     # chance that Hand-close (open hand, in the upright cup's cell) grasps the cup
  failed_grasp_topples: false # true: a failed grasp topples the cup (the paper's Fig. 8(a), bottom); false:
                             # it leaves the cup standing, as the bullet world does (plugins/grid/README.md)
  release: upright           # Hand-open with the cup in hand: upright (put down in the hand's cell) | topple
  lift: 0.02                 # a grasped cup is lifted this far above where it stood, metres
hand:
  open_half_size: [0.05, 0.04, 0.01]      # open hand: a flat, wide box (half extents x, y, z), metres
  closed_half_size: [0.035, 0.035, 0.028] # closed hand: a compact, taller box, metres
  shade: 0.6                 # gray level of the hand
  draw_arm: true             # draw the forearm from the shoulder to the hand
  shoulder: [0.30, -0.08, 0.15]  # the robot's right shoulder, metres
  arm_half_thickness: 0.02   # metres
  arm_shade: 0.5             # gray level of the arm
interactor:
  delay: [100, 300]          # uniform random delay [min, max] after a topple before it may act, control steps
                             # (longer than the random walk takes to cross the grid; docs/stand-in-world.md)
  hand_cells: null           # it acts only while the hand is in these cells [x_min, y_min, x_max, y_max];
                             # null: the half of the grid away from the cup's home ([5, 0, 9, 4] for the
                             # home (2, 2)); it waits while a closed hand is in the home cell
  arm_steps: 6               # control steps its arm is in the scene; the cup is upright again from step
                             # (arm_steps - 1) / 2 of them on
  returns: toppled           # toppled: it puts back a toppled cup; displaced: also an upright cup a release
                             # left away from home
  shoulder: [-0.05, 0.85, 0.30]  # where its arm comes from (across the table), metres
  shade: 0.8                 # gray level of its arm and hand
tray:
  cell: null                 # [x, y]: a flat tray lies on the table under this cell (not the cup's home);
                             # a cup released there stands on it (cup_on_tray) and the interactor brings
                             # it home after its delay, as it does a toppled one. null: no tray
  size: [0.08, 0.08, 0.01]   # full extents [x, y, thickness], metres
  shade: 0.7                 # gray level of the tray
table:
  center: [0.0, 0.35]        # table centre [x, y], metres (the top is at z = 0)
  size: [1.40, 0.80, 0.04]   # full extents [x, y, thickness], metres
  shade: 0.45                # gray level of the table
eyes:
  gaze: fixed                # fixed: both eyes verge on gaze_point; follow_pose: the head pans/tilts with the
                             # hand's cell (a harder condition: docs/stand-in-world.md, the view hides the cup)
  head: [0.0, -0.10, 0.40]   # midpoint between the eyes, metres
  gaze_point: [0.0, 0.30, 0.0]  # the point on the table the eyes look at, metres
  baseline: 0.068            # distance between the eyes, metres
  fov_y_deg: 50              # vertical field of view of each eye, degrees
  pan_amplitude_deg: 8       # follow_pose: pan from -8 (west column) to +8 degrees (east column)
  tilt_amplitude_deg: 4      # follow_pose: tilt from -4 (south row) to +4 degrees (north row)
left_hand:
  center: [-0.40, -0.05, 0.10]  # where the (unmodelled) left hand is kept, for RoadmapTask, metres
  radius: 0.10               # metres
