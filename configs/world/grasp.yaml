# The grasp world: the rules under which a grasp can happen and be seen, shared by every experiment
# that learns one (grasp.yaml, curious.yaml, continual.yaml: `defaults: {world: grasp}`).
# topple.yaml keeps the simulator's own world (`world: default`).
simulator:
  interactor:                  # the same knobs, meanings and units on both worlds
    hand_cells: [0, 0, 9, 4]   # it acts wherever the hand is, not only away from the cup
    delay: [20, 60]            # sooner, so a toppled cup is back before the next grasp attempt
    returns: displaced         # it also brings home a cup a grasp carried off and set down
  # Rules one world has and the other does not need (each world's README): the grid world's open
  # hand may enter the cup's cell from any side, as the Bullet hand does (only a closed one knocks
  # the cup over); the Bullet world holds a grasped cup upright and keeps a standing cup on its
  # exact spot between returns (a slow drift would itself be a slow feature), as the grid's cells do.
  when:
    bullet: {grasp_hold: upright, release_home: true, interactor: {return_radii: 0.15},
             cup: {home_jitter: 0}}
    grid: {cup: {safe_approach: any}}
