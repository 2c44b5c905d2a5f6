# stepmap-viewer: the windowed sample app (GLFW + Vulkan swapchain + Dear ImGui), with a headless
# mode that renders frames to PNG through the same code (what the tests use).
find_package(glfw3 3.3 QUIET)
pkg_check_modules(IMGUI QUIET IMPORTED_TARGET imgui)
if(NOT glfw3_FOUND OR NOT IMGUI_FOUND)
  message(FATAL_ERROR "stepmap-viewer needs GLFW and Dear ImGui (Debian: apt-get install libglfw3-dev libimgui-dev, "
                      "or scripts/setup.sh); configure with -DSTEPMAP_BUILD_VIEWER=OFF to build without it")
endif()

add_executable(stepmap-viewer
  viewer/main.cpp
  viewer/options.cpp
  viewer/models.cpp
  viewer/controls.cpp
  viewer/commands.cpp
  viewer/motion.cpp
  viewer/session.cpp
  viewer/headless.cpp
  viewer/soak_report.cpp
  viewer/window.cpp
  viewer/swapchain.cpp
  viewer/frame_record.cpp
  viewer/panel.cpp
  viewer/overlay.cpp)
# Debian's libimgui.a ships the GLFW and Vulkan backends (imgui_impl_glfw, imgui_impl_vulkan), with
# their headers in <includedir>/backends.
list(GET IMGUI_INCLUDE_DIRS 0 imgui_include)
target_include_directories(stepmap-viewer PRIVATE ${imgui_include}/backends)
target_link_libraries(stepmap-viewer PRIVATE stepmap_engine stepmap_cli glfw PkgConfig::IMGUI Vulkan::Vulkan)
# The Stanford scans and the deforming glTF samples: the source tree's assets/ (also $STEPMAP_ASSETS).
