find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs)
find_package(PkgConfig REQUIRED)
pkg_check_modules(OSMESA REQUIRED IMPORTED_TARGET osmesa)
pkg_check_modules(EGL REQUIRED IMPORTED_TARGET egl)

add_library(justask_renderer STATIC
  src/camera.cpp
  src/image.cpp
  src/renderer.cpp
  src/gl_renderer.cpp
  src/osmesa_backend.cpp
  src/egl_backend.cpp
  src/embree_renderer.cpp
  src/panorama.cpp
  src/snapshot.cpp
  src/skybox_view.cpp
)
target_include_directories(justask_renderer PUBLIC include PRIVATE src)
target_link_libraries(justask_renderer
  PUBLIC justask_scene justask_core
  PRIVATE PkgConfig::OSMESA PkgConfig::EGL opencv_core opencv_imgproc opencv_imgcodecs Threads::Threads)
