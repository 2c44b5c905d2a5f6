# The three programs' exit statuses (0, 1 runtime error, 2 usage error) and their one error line;
# every case stops before a frame is rendered.
if(TARGET stepmap-viewer)
  set(stepmap_exit_codes_viewer --viewer $<TARGET_FILE:stepmap-viewer>)
else()
  set(stepmap_exit_codes_viewer -k "not viewer")
endif()
stepmap_add_pytest(exit_codes FILE tests/exit_codes_test.py
                   ARGS --render $<TARGET_FILE:stepmap-render> --bench $<TARGET_FILE:stepmap-bench> ${stepmap_exit_codes_viewer}
                   LABELS cli quick TIMEOUT 300)
