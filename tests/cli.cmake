stepmap_add_pytest(cli_render FILE tests/cli_test.py ARGS --render $<TARGET_FILE:stepmap-render> LABELS gpu cli TIMEOUT 600)
