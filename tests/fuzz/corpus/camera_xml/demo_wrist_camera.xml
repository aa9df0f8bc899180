<?xml version="1.0"?>
<root>
  <!--This file stores intrinsic camera parameters used
   in the vpCameraParameters Class of ViSP available
   at https://visp.inria.fr/download/ .
   It can be read with the parse method of
   the vpXmlParserCamera class.-->
  <camera>
    <!--Name of the camera-->
    <name>wrist</name>
    <!--Size of the image on which camera calibration was performed-->
    <image_width>320</image_width>
    <image_height>240</image_height>
    <!--Intrinsic camera parameters computed for each projection model-->
    <model>
      <!--Projection model type-->
      <type>perspectiveProjWithoutDistortion</type>
      <!--Pixel ratio-->
      <px>280</px>
      <py>280</py>
      <!--Principal point-->
      <u0>159.5</u0>
      <v0>119.5</v0>
    </model>
    <!--Additional information-->
    <additional_information />
  </camera>
</root>
