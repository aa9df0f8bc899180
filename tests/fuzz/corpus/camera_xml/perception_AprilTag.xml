<?xml version="1.0"?>
<root>
  <!--Intrinsics of visp-images-data's AprilTag/AprilTag.pgm, from ViSP's testAprilTag.cpp-->
  <camera>
    <name>AprilTag</name>
    <image_width>640</image_width>
    <image_height>480</image_height>
    <model>
      <type>perspectiveProjWithoutDistortion</type>
      <px>615.1674805</px>
      <py>615.1675415</py>
      <u0>312.1889954</u0>
      <v0>243.4373779</v0>
    </model>
  </camera>
</root>
