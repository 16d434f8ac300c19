vbc_add_library(NAME vbc_synthesis
  SRCS mls.cc color_transfer.cc poisson.cc nearest_pixel.cc lighting.cc temporal_filter.cc
       synth_options.cc synth_options_json.cc plan_frames.cc mesh_view.cc shadow_caster.cc relighting.cc database_lighting.cc
       source_views.cc target_view.cc part_warp.cc detail_transfer.cc alternates.cc hole_fill.cc body.cc head.cc color_match.cc
       transition_blend.cc static_texture.cc static_fill.cc ground_shadows.cc compositing.cc synth.cc
       background_plate.cc synth_setup.cc synth_command.cc synth_summary.cc synth_shards.cc
  DEPS vbc_retrieval vbc_query vbc_database vbc_actor vbc_studio vbc_raster vbc_body vbc_camera vbc_util Eigen3::Eigen ${OpenCV_LIBS})

vbc_add_test(NAME mls_test
  SRCS mls_test.cc
  DEPS vbc_synthesis)

vbc_add_test(NAME synth_options_json_test
  SRCS synth_options_json_test.cc
  DEPS vbc_synthesis)

vbc_add_test(NAME blending_test
  SRCS blending_test.cc
  DEPS vbc_synthesis)

# End to end on a small studio capture (needs the pipeline to film one).
vbc_add_test(NAME synth_test
  SRCS synth_test.cc synth_deghost_test.cc synth_compositing_test.cc synth_input_test.cc synth_shards_test.cc synth_test_util.cc
  DEPS vbc_synthesis vbc_pipeline)

vbc_add_test(NAME temporal_filter_test
  SRCS temporal_filter_test.cc detail_transfer_test.cc
  DEPS vbc_synthesis)
set_source_files_properties(mls.cc PROPERTIES COMPILE_OPTIONS "-fopenmp-simd")

vbc_add_test(NAME lighting_test
  SRCS lighting_test.cc
  DEPS vbc_synthesis)
