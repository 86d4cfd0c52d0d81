encoder:
  plugin: /nonexistent/dir/skillab_encoder_x.so
