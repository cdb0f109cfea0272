# Sourced by the build scripts: compile through ccache when it is installed
# (scripts/install-deps.sh installs it), so a rebuild of unchanged sources on
# the same machine, in any clone, costs a cache look-up. The cache lives in
# $CCACHE_DIR (default ~/.ccache); paths are hashed relative to the clone, so
# two clones of one commit share entries. DPNAV_NO_CCACHE=1 turns it off.
if [[ -z ${DPNAV_NO_CCACHE:-} ]] && command -v ccache >/dev/null; then
  export CMAKE_CXX_COMPILER_LAUNCHER=${CMAKE_CXX_COMPILER_LAUNCHER:-ccache}
  export CMAKE_C_COMPILER_LAUNCHER=${CMAKE_C_COMPILER_LAUNCHER:-ccache}
  export CCACHE_BASEDIR=${CCACHE_BASEDIR:-$PWD}
  export CCACHE_NOHASHDIR=${CCACHE_NOHASHDIR:-1}
  export CCACHE_MAXSIZE=${CCACHE_MAXSIZE:-20G}
fi
