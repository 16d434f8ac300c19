vbc_add_library(NAME vbc_eval
  SRCS metrics.cc detail.cc flip_model.cc flip.cc flip_reference.cc frame_sequence.cc
       metrics_plot.cc eval_outputs.cc evaluate.cc per_frame_csv.cc
  DEPS vbc_util opencv_core opencv_imgproc opencv_imgcodecs opencv_video)

vbc_add_test(NAME eval_test
  SRCS metrics_test.cc detail_test.cc flip_test.cc frame_sequence_test.cc evaluate_test.cc
  DEPS vbc_eval)
