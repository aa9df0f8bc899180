vbc_add_gtest(perception tag_family LIBS vbc::perception LABELS unit)
