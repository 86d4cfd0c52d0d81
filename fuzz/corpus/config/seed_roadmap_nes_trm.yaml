# Roadmap `nes_trm`: the task-relevant roadmap (Stollenga et al. 2013) grown with xNES. For each cell of the
# simulator's task grid (10 x 5 hand targets on a plane above the table) it finds a posture minimising
#   task_weight |hand - target|^2 + palm_weight (1 - cos palm tilt) + gaze_weight (1 - cos gaze error)
#   + left_hand_weight (distance of the left hand outside its region)^2 + smooth_weight |q - q_start|^2
#   + limit_weight |q - clamp(q)|^2       (the cost is evaluated at clamp(q): limits are hard)
# growing outward from a seed cell, each node warm-started from a solved neighbour. The result is cached in
# the cache dir under a hash of the chain, the task, every parameter below and the seed.
plugin: nes_trm
optimizer: xnes          # xnes (full covariance) or snes (separable, for chains with many joints)
population: 0            # samples per generation, lambda; 0 = 4 + floor(3 ln d), d = number of joints
seed_generations: 3000   # xNES generations for the seed node (searched from the home posture)
node_generations: 800    # xNES generations for a node warm-started from a neighbour
seed_sigma: 0.3          # rad, initial step size of the seed node's searches
node_sigma: 0.05         # rad, initial step size of a warm-started search (doubled on each retry)
warm_shape: 0.5          # 0..1, weight of the neighbour's final search shape in a warm start (0 = isotropic)
seed_restarts: 3         # extra seed-node searches from uniformly random postures; the best is kept
retries: 3               # extra searches (other neighbours, wider steps) for a node outside tolerance
x_tol: 1.0e-6            # rad, a search stops when every joint's standard deviation is below this
task_weight: 1.0e+4      # cost per m^2 of hand error (1 cm costs 1)
palm_weight: 100.0       # cost per unit of (1 - cos palm tilt) (10 deg costs 1.5)
gaze_weight: 10.0        # cost per unit of (1 - cos angle between gaze and the direction to the gaze target)
left_hand_weight: 1.0e+4 # cost per m^2 of left-hand distance outside its region
limit_weight: 1.0e+4     # cost per rad^2 (or m^2) of a sample outside the joint limits (evaluated clamped)
smooth_weight: 1.0e-3    # cost per rad^2 of distance from the start posture (picks among redundant postures)
refine_steps: 0          # damped least-squares (Levenberg-Marquardt) steps after xNES; 0 = xNES only
refine_damping: 1.0e-3   # initial Levenberg-Marquardt damping of that refinement
seed_cell: [-1, -1]      # [x, y] of the cell the growth starts from; -1 = the middle column / row
max_task_error: 0.002    # m, a node beyond it is retried, then reported in a warning
max_palm_tilt_deg: 3.0   # deg, likewise for the palm tilt
strict: false            # true: fail the build when a node stays outside tolerance (false: warn)
