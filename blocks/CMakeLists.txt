# plcrt_blocks: the standard block library. Pure math in blocks/math (usable on its own), block
# adapters per family in blocks/<family>, registration in blocks/src/standard.cpp.
# Explicit sources: a new file is added here on purpose, not picked up by a glob.
set(PLCRT_BLOCKS_SOURCES
    src/adaptive/adaptive_blocks.cpp
    src/adaptive/arc_axis.cpp
    src/adaptive/register.cpp
    src/basic/basic_math.cpp
    src/basic/debug_load.cpp
    src/basic/discrete_core.cpp
    src/basic/discrete_filters.cpp
    src/basic/lookup_rate.cpp
    src/basic/math_core.cpp
    src/basic/math_ops.cpp
    src/basic/plant_core.cpp
    src/basic/register.cpp
    src/basic/signal_core.cpp
    src/basic/signal_routing.cpp
    src/basic/signal_sources.cpp
    src/control/pid_block.cpp
    src/control/position_blocks.cpp
    src/control/register.cpp
    src/fuzzy/blocks.cpp
    src/fuzzy/fis.cpp
    src/fuzzy/fis_io.cpp
    src/fuzzy/pid_gains.cpp
    src/fuzzy/register.cpp
    src/kinematics/delta_blocks.cpp
    src/kinematics/register.cpp
    src/lqr/lqr_gain.cpp
    src/lqr/register.cpp
    src/lqr/state_feedback.cpp
    src/math/butterworth.cpp
    src/math/delta_kinematics.cpp
    src/math/friction.cpp
    src/math/lm_train.cpp
    src/math/mlp.cpp
    src/math/pid.cpp
    src/math/riccati.cpp
    src/math/rls.cpp
    src/math/trajectory.cpp
    src/math/valve_signal.cpp
    src/nn/nn_blocks.cpp
    src/nn/register.cpp
    src/standard.cpp
    src/trajectory/register.cpp
    src/trajectory/trajectory_blocks.cpp
    src/valve/register.cpp
    src/valve/valve_signal_blocks.cpp
)
add_library(plcrt_blocks STATIC ${PLCRT_BLOCKS_SOURCES})
add_library(plcrt::blocks ALIAS plcrt_blocks)
set_target_properties(plcrt_blocks PROPERTIES EXPORT_NAME blocks)
target_include_directories(plcrt_blocks PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
                                               $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(plcrt_blocks PUBLIC plcrt_runtime Eigen3::Eigen
                      PRIVATE $<BUILD_INTERFACE:plcrt_options> slicot
                              LAPACK::LAPACK gfortran)
# (riccati.cpp costs 250 s to compile under the sanitizers against 88 s plain, but it cannot be
# left uninstrumented: Eigen picks its aligned allocator by __SANITIZE_ADDRESS__, so a matrix
# allocated in an instrumented file and freed in a plain one is a bad free. Measured in CI.)
