# Renderer `osmesa`: offscreen OpenGL (OSMesa, llvmpipe) of the simulator's SceneView, one gray image per
# camera, concatenated camera after camera (row-major, top row first), values in [0, 1].
plugin: osmesa
width: 100              # pixels per camera image (the paper: 100)
height: 75              # pixels per camera image (the paper: 75); I = width * height * cameras = 15000
cameras: 2              # cameras every scene must have (left and right eye); another count is an error
fov_y_deg: 0            # vertical field of view in degrees, in [0, 180); 0 = use each Camera's own fov_y_deg
ambient: 0.35           # ambient light intensity in [0, 1]: gray = shade * (ambient + diffuse * cos(angle))
diffuse: 0.65           # intensity of the directional light (SceneView::light_direction), in [0, 1]
noise_stddev: 0         # standard deviation of Gaussian pixel noise, in gray units of [0, 1]; 0 = none.
                        # Drawn from the renderer's seeded stream; noisy values are clamped to [0, 1]
near_clip: 0.01         # near clipping distance, metres
far_clip: 20            # far clipping distance, metres (must exceed near_clip)
cylinder_segments: 64   # most facets around a cylinder (3..1024); fewer when it is small in the image
sphere_segments: 48     # most facets around a sphere (4..1024), half as many from pole to pole
facet_error_px: 0.25    # largest gap, pixels, between a round outline and its facets: sets the facets per
                        # primitive and camera from its size in the image; 0 = always the most
