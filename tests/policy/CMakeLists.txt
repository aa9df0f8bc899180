vbc_add_gtest(policy dataset LIBS vbc::policy LABELS unit)
vbc_add_gtest(policy preprocess LIBS vbc::policy LABELS unit)
vbc_add_gtest(policy model LIBS vbc::policy LABELS unit)
vbc_add_gtest(policy train LIBS vbc::policy nlohmann_json::nlohmann_json LABELS unit)
