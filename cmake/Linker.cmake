# The linker (TSTSIM_LINKER, default auto: mold when the compiler can use it, else the default).
#
# Every test program, the corpus replayers and `tstsim` link the project's static libraries; with
# GNU ld each such link took seconds of CPU, and the links are the last steps of a build (its
# serial tail). mold (Debian package `mold`, installed by scripts/setup.sh) links the same
# objects in a fraction of that. docs/build.md has the measurements.

set(TSTSIM_LINKER auto CACHE STRING
    "Linker: auto (mold when usable, else the compiler's default), mold, gold, lld or default")
set_property(CACHE TSTSIM_LINKER PROPERTY STRINGS auto mold gold lld default)

if(TSTSIM_LINKER STREQUAL "auto" OR TSTSIM_LINKER MATCHES "^(mold|gold|lld)$")
  include(CheckLinkerFlag)
  if(TSTSIM_LINKER STREQUAL "auto")
    set(_tstsim_ld mold)
  else()
    set(_tstsim_ld ${TSTSIM_LINKER})
  endif()
  check_linker_flag(CXX -fuse-ld=${_tstsim_ld} TSTSIM_LINKER_HAS_${_tstsim_ld})
  if(TSTSIM_LINKER_HAS_${_tstsim_ld})
    add_link_options(-fuse-ld=${_tstsim_ld})
    message(STATUS "tstsim: linking with ${_tstsim_ld}")
  elseif(NOT TSTSIM_LINKER STREQUAL "auto")
    message(FATAL_ERROR "TSTSIM_LINKER=${TSTSIM_LINKER}: the compiler cannot link with -fuse-ld=${_tstsim_ld}")
  else()
    message(STATUS "tstsim: mold not found, linking with the compiler's default linker")
  endif()
elseif(NOT TSTSIM_LINKER STREQUAL "default")
  message(FATAL_ERROR "TSTSIM_LINKER must be auto, mold, gold, lld or default, not '${TSTSIM_LINKER}'")
endif()
