encoder: test_good
plugin_paths: [my_plugins, /abs/plugins]
