vbc_add_gtest(app registry_file LIBS vbc::app LABELS unit)
vbc_add_gtest(app camera_file LIBS vbc::app LABELS unit)
