vbc_add_gtest(control phase LIBS vbc::control LABELS unit)
