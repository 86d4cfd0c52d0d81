encoder:
  plugin: no_such_encoder
