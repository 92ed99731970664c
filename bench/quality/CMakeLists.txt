# The motion-quality figures of issue 9 (prints a table, asserts nothing): edits through a mwarp
# binary (this build's by default, --mwarp PATH for another), measured with this build's FK.
mwarp_bench(quality_bench SOURCES quality_bench.cc DEPS mwarp::ik mwarp::bvh nlohmann_json::nlohmann_json)
target_compile_definitions(quality_bench PRIVATE MWARP_BINARY="$<TARGET_FILE:mwarp>")
add_dependencies(quality_bench mwarp)
# Which elbow swivel rule predicts captured motion best (README "Elbow swivel").
mwarp_bench(swivel_study SOURCES swivel_study.cc DEPS mwarp::ik mwarp::bvh)
# Pops next to keys (issue 20): hard goals edited in process, joint speeds against the capture's.
mwarp_bench(pops_bench SOURCES pops_bench.cc DEPS mwarp::edit mwarp::load)
# The learned swivel model (src/ik/swivel_model.h): trains it (--write the coefficients header),
# prints held-out figures.
mwarp_bench(swivel_train SOURCES swivel_train.cc DEPS mwarp::ik mwarp::bvh)
# Capture reconstruction: the solved elbow against the captured one 1/12 s to 1 s ahead, per rule.
mwarp_bench(capture_reconstruction SOURCES capture_reconstruction.cc DEPS mwarp::ik mwarp::bvh)
