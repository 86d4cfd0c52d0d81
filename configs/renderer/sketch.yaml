# Renderer `sketch`: procedural drawing of any SceneView without OpenGL (flat-shaded faces, inverse-depth
# test, seeded pixel noise), one gray image per camera, concatenated camera after camera (row-major, top
# row first), values in [0, 1]. Fast enough for the grid world's end-to-end runs.
plugin: sketch
width: 100              # pixels per camera image (the paper: 100)
height: 75              # pixels per camera image (the paper: 75); I = width * height * cameras = 15000
cameras: 2              # cameras every scene must have (left and right eye); another count is an error
fov_y_deg: 0            # vertical field of view in degrees, in [0, 179]; 0 = use each Camera's own fov_y_deg
ambient: 0.35           # ambient light in [0, 1]: gray = shade * (ambient + diffuse * max(0, cos(angle)))
diffuse: 0.65           # intensity of the directional light (SceneView::light_direction), in [0, 1]
noise_stddev: 0.02      # standard deviation of the pixel noise, gray units of [0, 1]; 0 = none; clamped after
noise_model: fast       # fast: counter-based hash, Irwin-Hall(4) (exact mean and sd, bounded at 3.46 sd);
                        # exact: a true Gaussian per pixel from the seeded stream (slower; plugins/sketch/README.md)
cylinder_segments: 12   # side faces of a cylinder's polygonal outline (3..64)
near_clip: 0.01         # near clipping distance, metres
