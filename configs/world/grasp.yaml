# The grasp world: the rules under which a grasp can happen and be seen, shared by every experiment
# that learns one (grasp.yaml, curious.yaml, continual.yaml: `defaults: {world: grasp}`).
# topple.yaml keeps the simulator's own world (`world: default`).
simulator:
  when:
    # interactor_hand_cells: the interactor acts wherever the hand is, not only east of the cup;
    # interactor_delay: it acts sooner, so a toppled cup is back before the next grasp attempt;
    # interactor_returns: displaced: it also brings home a cup a grasp carried off and set down;
    # grasp_hold: upright: a grasped cup is held standing, so repeated grasps at home keep working;
    # release_home, interactor_return_radii, cup_home_jitter 0: a standing cup stays on its exact
    # spot between returns instead of drifting (a slow drift is itself a slow feature).
    bullet: {interactor_hand_cells: [0, 0, 9, 4], interactor_delay: [20, 60], interactor_returns: displaced,
             grasp_hold: upright, release_home: true, interactor_return_radii: 0.15, cup_home_jitter: 0}
    # The same rules on the grid world: an open hand enters the cup's cell from any side (only a
    # closed one knocks the cup over); the interactor acts anywhere, sooner, and brings a
    # displaced cup home.
    grid: {cup: {safe_approach: any}, interactor: {keep_out: [], delay: [20, 60], returns: displaced}}
