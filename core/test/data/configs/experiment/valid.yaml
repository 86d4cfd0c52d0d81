# A config the kernel accepts: only an encoder section (the pipeline's sections all have defaults).
encoder: test_good
seed: 7
