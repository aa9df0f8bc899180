# Every third-party dependency of vbc, found once. All come from Debian 12 packages
# (see scripts/setup.sh for the package names).

find_package(Threads REQUIRED)
find_package(VISP 3.5 REQUIRED COMPONENTS
  visp_core visp_vision visp_klt visp_mbt visp_visual_features visp_vs visp_io visp_robot)
find_package(apriltag 3.3 CONFIG REQUIRED)          # system libapriltag, all families
find_package(OpenCV 4.6 REQUIRED COMPONENTS core imgproc imgcodecs videoio calib3d dnn video ml tracking)
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(Simbody CONFIG REQUIRED)                # targets SimTKcommon SimTKmath SimTKsimbody
find_package(urdfdom CONFIG REQUIRED)
find_package(Torch REQUIRED)
find_package(ONNX CONFIG REQUIRED)
find_package(OpenGL REQUIRED COMPONENTS OpenGL EGL)
find_package(yaml-cpp REQUIRED)
find_package(CLI11 CONFIG REQUIRED)
find_package(spdlog REQUIRED)
find_package(nlohmann_json 3.11 REQUIRED)
find_package(ZLIB REQUIRED)                          # gzip-compressed IDX files (MNIST format)
find_package(HDF5 REQUIRED COMPONENTS C)             # robomimic HDF5 files (vbc dataset export/import)
# Image headers read before decoding (app/io/image_header.hpp): the codecs' own libraries.
find_package(JPEG REQUIRED)
find_package(PNG REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(STB REQUIRED IMPORTED_TARGET stb)
find_package(TIFF 4.5 REQUIRED)
pkg_check_modules(WEBP REQUIRED IMPORTED_TARGET libwebp)

# The image data set with ground truth that perception and calibration tests use.
set(VBC_VISP_IMAGES_DIR "/usr/share/visp-images-data/ViSP-images" CACHE PATH
    "Root of Debian's visp-images-data (tests that need it skip when it is absent)")
