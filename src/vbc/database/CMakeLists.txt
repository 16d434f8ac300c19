vbc_add_library(NAME vbc_database
  SRCS sqlite.cc blobs.cc registration.cc image_store.cc catalog.cc catalog_frames.cc db_info.cc db_export.cc db_subset.cc
       capture_import.cc import_sources.cc catalog_tracking.cc catalog_masks.cc plate_files.cc retrieval_views.cc
       catalog_merge.cc shard.cc db_merge.cc
  DEPS vbc_raster vbc_camera vbc_body vbc_util SQLite::SQLite3
       ${OpenCV_LIBS})

vbc_add_test(NAME database_test
  SRCS registration_test.cc image_store_test.cc catalog_test.cc db_info_test.cc
       capture_import_test.cc plate_files_test.cc db_export_test.cc
  DEPS vbc_database)
