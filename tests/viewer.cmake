# stepmap-viewer end to end: headless frames, scripted input and bad input; the window under Xvfb.
if(TARGET stepmap-viewer)
  find_package(Python3 REQUIRED COMPONENTS Interpreter)
  add_test(NAME viewer_headless COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_LIST_DIR}/viewer_test.py
           $<TARGET_FILE:stepmap-viewer> headless $<TARGET_FILE:stepmap-render> WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
  set_tests_properties(viewer_headless PROPERTIES LABELS "gpu;cli;viewer" ENVIRONMENT "STEPMAP_VALIDATION=1" TIMEOUT 600)
  add_test(NAME viewer_window COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_LIST_DIR}/viewer_test.py
           $<TARGET_FILE:stepmap-viewer> window WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
  set_tests_properties(viewer_window PROPERTIES LABELS "gpu;viewer;xvfb" ENVIRONMENT "STEPMAP_VALIDATION=1" TIMEOUT 600
                       SKIP_RETURN_CODE 77)
endif()

# The Renderer's live changes the viewer relies on (setMaterial, the radiance-only view).
stepmap_add_test(renderer_live_tests SOURCES ${CMAKE_CURRENT_LIST_DIR}/renderer_live_test.cpp LABELS gpu)

# Alternate-frame rendering on two devices (render/alternate_frames.h), which stepmap-bench times.
stepmap_add_test(alternate_frames_tests SOURCES ${CMAKE_CURRENT_LIST_DIR}/alternate_frames_test.cpp LABELS gpu)
