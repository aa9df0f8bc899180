# Tests that train or use the LibTorch twin link the training module, vbc::policy_torch; the
# others link vbc::policy alone, as vbc does.
vbc_add_gtest(policy dataset LIBS vbc::policy LABELS unit)
vbc_add_gtest(policy verify_dataset LIBS vbc::policy LABELS unit)
vbc_add_gtest(policy preprocess LIBS vbc::policy LABELS unit)
vbc_add_gtest(policy model LIBS vbc::policy_torch LABELS unit)
vbc_add_gtest(policy train LIBS vbc::policy_torch nlohmann_json::nlohmann_json LABELS unit)
vbc_add_gtest(policy cli LIBS vbc::policy nlohmann_json::nlohmann_json LABELS integration)
add_dependencies(test_policy_cli vbc)
# Spawns vbc train as two ranks on localhost and reads both checkpoints with LibTorch.
vbc_add_gtest(policy distributed LIBS vbc::policy ${TORCH_LIBRARIES} LABELS integration TIMEOUT 300)
if(TARGET test_policy_distributed)
  add_dependencies(test_policy_distributed vbc vbc_policy_torch)
endif()
vbc_add_gtest(policy phase_filter LIBS vbc::policy LABELS unit)
vbc_add_gtest(policy palette_transfer LIBS vbc::policy_torch LABELS unit TIMEOUT 300)
vbc_add_gtest(policy idx LIBS vbc::policy ZLIB::ZLIB LABELS unit)
vbc_add_gtest(policy baselines LIBS vbc::policy LABELS unit)
vbc_add_gtest(policy grey LIBS vbc::policy_torch ZLIB::ZLIB nlohmann_json::nlohmann_json LABELS unit TIMEOUT 300)
