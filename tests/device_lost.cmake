# A lost device, injected by the engine's fault hook ($STEPMAP_FAULT_DEVICE_LOST): the tools exit 1
# with one line and no output, the viewer recreates its context and goes on (issue 28).
if(TARGET stepmap-viewer AND TARGET stepmap-render AND TARGET stepmap-bench)
  stepmap_add_pytest(device_lost FILE tests/device_lost_test.py
                     ARGS --render $<TARGET_FILE:stepmap-render> --bench $<TARGET_FILE:stepmap-bench>
                          --viewer $<TARGET_FILE:stepmap-viewer>
                     LABELS gpu cli viewer TIMEOUT 300)
endif()
