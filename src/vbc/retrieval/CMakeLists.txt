vbc_add_library(NAME vbc_retrieval
  SRCS retrieval.cc match_sequences.cc plan.cc plan_io.cc make_plan.cc plan_view.cc retrieve.cc
  DEPS vbc_query vbc_database vbc_actor vbc_raster vbc_body vbc_camera vbc_util ${OpenCV_LIBS})

vbc_add_test(NAME retrieval_test
  SRCS retrieval_test.cc
  DEPS vbc_retrieval)

vbc_add_test(NAME plan_view_test
  SRCS plan_view_test.cc
  DEPS vbc_retrieval)
