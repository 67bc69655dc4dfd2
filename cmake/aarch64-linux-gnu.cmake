# Cross build for 64-bit Arm Linux (Jetson, Graviton) with Debian's g++-aarch64-linux-gnu and the arm64
# multiarch libraries (`dpkg --add-architecture arm64`, packages :arm64 in /usr/lib/aarch64-linux-gnu).
# No sysroot: Debian's cross compiler already searches the multiarch folders, and CMake finds the
# :arm64 config files (TBB, spdlog, fmt, GTest) under /usr/lib/aarch64-linux-gnu/cmake. HDF5's
# development package is not co-installable, so tools/aarch64_check.sh unpacks it and passes HDF5_ROOT.
#
#   cmake -S . -B build/aarch64 --toolchain cmake/aarch64-linux-gnu.cmake
#
# Tests run under qemu-user through CMAKE_CROSSCOMPILING_EMULATOR (gtest discovery and ctest alike);
# `-L /`: the emulated program's loader is the arm64 multiarch one (/lib/ld-linux-aarch64.so.1, package
# libc6:arm64), the same glibc build as the libc.so.6 it then loads from /lib/aarch64-linux-gnu. The cross
# toolchain's own copy (/usr/aarch64-linux-gnu/lib, package libc6-arm64-cross) is another build: its loader
# with the multiarch libc disagree on the private layout of the loader's data, and pthread_create and
# fork() then loop forever walking the thread-stack lists (seen with 2.36-8 cross, 2.36-9+deb12u15 arm64).
set(CMAKE_SYSTEM_NAME Linux)
set(CMAKE_SYSTEM_PROCESSOR aarch64)
set(CMAKE_C_COMPILER aarch64-linux-gnu-gcc)
set(CMAKE_CXX_COMPILER aarch64-linux-gnu-g++)
set(CMAKE_LIBRARY_ARCHITECTURE aarch64-linux-gnu)

find_program(DECLASH_QEMU_AARCH64 NAMES qemu-aarch64 qemu-aarch64-static)
if(DECLASH_QEMU_AARCH64)
  set(CMAKE_CROSSCOMPILING_EMULATOR ${DECLASH_QEMU_AARCH64} -L /)
endif()

# programs (git, h5cc) from the build machine; libraries, headers and packages for the target only
# where they are found through CMAKE_LIBRARY_ARCHITECTURE (the multiarch folders)
set(CMAKE_FIND_ROOT_PATH_MODE_PROGRAM NEVER)

# pkg-config (libzip, libdeflate) reads the arm64 .pc files only, never the build machine's
set(ENV{PKG_CONFIG_LIBDIR} "/usr/lib/aarch64-linux-gnu/pkgconfig:/usr/share/pkgconfig")
set(ENV{PKG_CONFIG_PATH} "")
