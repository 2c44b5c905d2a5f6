# stepmap-viewer end to end: headless frames, scripted input and bad input; the window under Xvfb.
if(TARGET stepmap-viewer)
  stepmap_add_pytest(viewer_headless FILE tests/viewer_test.py
                     ARGS --viewer $<TARGET_FILE:stepmap-viewer> --render $<TARGET_FILE:stepmap-render> -m "not window"
                     LABELS gpu cli viewer ENVIRONMENT STEPMAP_VALIDATION=1 TIMEOUT 600)
  # Without xvfb-run every window test skips, and says so (tests/pytest.ini has -rs).
  stepmap_add_pytest(viewer_window FILE tests/viewer_test.py ARGS --viewer $<TARGET_FILE:stepmap-viewer> -m window
                     LABELS gpu viewer xvfb ENVIRONMENT STEPMAP_VALIDATION=1 TIMEOUT 600
                     SKIP_REGULAR_EXPRESSION "xvfb-run is not installed")
endif()

# The Renderer's live changes the viewer relies on (setMaterial, the radiance-only view).
stepmap_add_test(renderer_live_tests SOURCES ${CMAKE_CURRENT_LIST_DIR}/renderer_live_test.cpp LABELS gpu)

# Alternate-frame rendering on two devices (render/alternate_frames.h), which stepmap-bench times.
stepmap_add_test(alternate_frames_tests SOURCES ${CMAKE_CURRENT_LIST_DIR}/alternate_frames_test.cpp LABELS gpu)
