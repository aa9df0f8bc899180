vbc_add_gtest(app registry_file LIBS vbc::app LABELS unit)
