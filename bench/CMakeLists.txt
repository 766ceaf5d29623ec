# The benchmark tools (not built by default; scripts/bench.sh turns them on).
find_package(CGAL REQUIRED)
add_executable(medskel_bench_cgal cgal_skeleton.cpp)
target_link_libraries(medskel_bench_cgal PRIVATE CGAL::CGAL Eigen3::Eigen medskel::io)
target_compile_definitions(medskel_bench_cgal PRIVATE CGAL_EIGEN3_ENABLED)
add_executable(medskel_bench_quality quality.cpp)
target_link_libraries(medskel_bench_quality PRIVATE medskel::curve_skeleton medskel::io)
