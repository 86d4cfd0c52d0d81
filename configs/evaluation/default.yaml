# Evaluation against the ground truth (after learning; never fed back): the code's defaults (`defaults:
# {evaluation: default}`; core/src/pipeline/README.md, "Evaluation").
enabled: true          # score the abstractions and skills against the ground truth
samples: 4000          # fresh exploration run each abstraction is scored on
episodes: 100          # skill episodes from random initiation states, cell and hand drawn (and as many
                       # random-walk episodes from the same states)
horizon: 0             # steps per episode; 0: the skill's timeout
min_minority: 0.005    # labels rarer than this in the run cannot be matched
random_walk: true      # also score each abstraction on a fresh random walk (when its option is not one)
