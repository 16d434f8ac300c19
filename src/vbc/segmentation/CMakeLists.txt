# Segmentation (DESIGN.md §10 item 2): foreground masks from background plates, refined by the
# projected tracked mesh.
vbc_add_library(NAME vbc_segmentation
  SRCS background_subtraction.cc mask_cleanup.cc
       prior_refinement.cc segment_view.cc
  DEPS vbc_util ${OpenCV_LIBS})

vbc_add_test(NAME segmentation_test SRCS segmentation_test.cc DEPS vbc_segmentation)
