rosbag2_bagfile_information:
  version: 5
  storage_identifier: mcap
  relative_file_paths:
  - run_0.mcap
  - run_1.mcap
  - run_2.mcap
