# End-to-end tests: the vbc binary on real files (VBC_BINARY).
vbc_add_gtest(e2e detect LIBS opencv_imgcodecs opencv_imgproc opencv_videoio
              nlohmann_json::nlohmann_json LABELS integration)
add_dependencies(test_e2e_detect vbc)
vbc_add_gtest(e2e calibrate LIBS vbc::perception visp_robot visp_io yaml-cpp nlohmann_json::nlohmann_json
              LABELS integration TIMEOUT 300)
add_dependencies(test_e2e_calibrate vbc)
vbc_add_gtest(e2e collect LIBS yaml-cpp nlohmann_json::nlohmann_json opencv_videoio LABELS integration TIMEOUT 600)
add_dependencies(test_e2e_collect vbc)
vbc_add_gtest(e2e run LIBS vbc::app_io yaml-cpp nlohmann_json::nlohmann_json opencv_videoio
              LABELS integration TIMEOUT 300)
add_dependencies(test_e2e_run vbc)
vbc_add_gtest(e2e run_demo LIBS nlohmann_json::nlohmann_json opencv_videoio LABELS integration slow TIMEOUT 900)
add_dependencies(test_e2e_run_demo vbc)
vbc_add_gtest(e2e sim_learned LIBS yaml-cpp nlohmann_json::nlohmann_json LABELS integration TIMEOUT 300)
add_dependencies(test_e2e_sim_learned vbc)
vbc_add_gtest(e2e sim_parallel LIBS yaml-cpp nlohmann_json::nlohmann_json LABELS integration TIMEOUT 600)
add_dependencies(test_e2e_sim_parallel vbc)
vbc_add_gtest(e2e dataset LIBS vbc::policy nlohmann_json::nlohmann_json opencv_imgproc LABELS integration TIMEOUT 120)
add_dependencies(test_e2e_dataset vbc)
vbc_add_gtest(e2e sim_faults LIBS yaml-cpp nlohmann_json::nlohmann_json LABELS integration TIMEOUT 600)
add_dependencies(test_e2e_sim_faults vbc)
# The kill harness of crash-safe files (issue 14): 3 x VBC_KILL_COUNT (default 20) kills.
vbc_add_gtest(e2e kill_resume LIBS vbc::policy yaml-cpp nlohmann_json::nlohmann_json LABELS integration slow TIMEOUT 5400)
add_dependencies(test_e2e_kill_resume vbc)
vbc_add_gtest(e2e sim_record LIBS yaml-cpp nlohmann_json::nlohmann_json LABELS integration TIMEOUT 300)
add_dependencies(test_e2e_sim_record vbc)
vbc_add_gtest(e2e sim_expert LIBS nlohmann_json::nlohmann_json LABELS integration TIMEOUT 300)
add_dependencies(test_e2e_sim_expert vbc)
