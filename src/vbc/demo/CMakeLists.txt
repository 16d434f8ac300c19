vbc_add_library(NAME vbc_demo
  SRCS compare_video.cc demo.cc holdout.cc three_modes.cc
  DEPS vbc_report vbc_synthesis vbc_pipeline vbc_eval vbc_retrieval vbc_query vbc_database vbc_actor vbc_util ${OpenCV_LIBS})

vbc_add_test(NAME demo_test
  SRCS demo_test.cc
  DEPS vbc_demo)

vbc_add_test(NAME holdout_test
  SRCS holdout_test.cc
  DEPS vbc_demo)
