# serve: `justask serve`, the web app where a person answers the agent (docs/SERVE.md): the HTTP
# server (Debian's cpp-httplib), the sessions, and the page's files in web/.
find_package(PkgConfig REQUIRED)
pkg_check_modules(HTTPLIB REQUIRED IMPORTED_TARGET cpp-httplib)
file(GLOB JUSTASK_SERVE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(justask_serve STATIC ${JUSTASK_SERVE_SOURCES})
target_include_directories(justask_serve PUBLIC include PRIVATE src)
target_link_libraries(justask_serve PUBLIC justask_train justask_renderer justask_tasks justask_navgraph justask_core
  PkgConfig::HTTPLIB Threads::Threads)
# Where the page's files are when neither JUSTASK_WEB nor a folder next to the program has them.
target_compile_definitions(justask_serve PRIVATE JUSTASK_SERVE_WEB_DIR="${CMAKE_CURRENT_SOURCE_DIR}/web")
