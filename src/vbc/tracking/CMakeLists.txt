# Performance capture (paper §4, DESIGN.md §10): fits the actor's skeleton pose to a multi-view
# time step's masks, images and (optionally) 2D keypoints and 3D markers.

# Readers of other tools' poses: OpenPose-style keypoint JSON, OpenSim/Pose2Sim TRC markers.
set(VBC_TRACKING_IO_SRCS
  keypoints_io.cc keypoints3d_io.cc markers_io.cc
)
set(VBC_TRACKING_IO_TESTS
  keypoints_io_test.cc keypoints3d_io_test.cc markers_io_test.cc
)

# The tracker.
set(VBC_TRACKING_SRCS
  pose_parameters.cc articulated_model.cc projection.cc mask_field.cc
  silhouette_terms.cc point_terms.cc collision_term.cc colour_term.cc frame_tracker.cc initialization.cc
  limb_search.cc flow_targets.cc surface_colours.cc visibility.cc
  sequence_tracker.cc
)

# Actor fitting: the template's bone lengths and girths adapted to a database's silhouettes.
set(VBC_ACTOR_FIT_SRCS
  actor_shape.cc actor_fit.cc
)
set(VBC_TRACKING_TESTS
  tracking_test.cc actor_shape_test.cc surface_colours_test.cc
)

vbc_add_library(NAME vbc_tracking
  SRCS ${VBC_TRACKING_IO_SRCS} ${VBC_TRACKING_SRCS} ${VBC_ACTOR_FIT_SRCS}
  DEPS vbc_raster vbc_camera vbc_body vbc_geometry vbc_util Ceres::ceres ${OpenCV_LIBS})

if(VBC_TRACKING_IO_TESTS)
  vbc_add_test(NAME tracking_io_test SRCS ${VBC_TRACKING_IO_TESTS} DEPS vbc_tracking)
endif()
if(VBC_TRACKING_TESTS)
  vbc_add_test(NAME tracking_test SRCS ${VBC_TRACKING_TESTS} DEPS vbc_tracking vbc_actor vbc_motion)
endif()
