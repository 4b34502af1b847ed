#!/usr/bin/env bash
# Build GridPACK's full-Y dynamic simulation (dsf.x) with the bus-voltage patch.
# A peer for tests/export/test_gridpack_peer.py's data; not a dependency of the
# package and not run by CI.  Debian 12, 2 cores: about 15 minutes.
#
# usage: build.sh MIRROR_GIT_DIR BUILD_DIR
#   MIRROR_GIT_DIR  a git directory of GridOPTICS/GridPACK (checked: bea5ce1a)
#   BUILD_DIR       where the source is written and built (outside the repository)
# dsf.x ends up in BUILD_DIR/src/build/applications/dynamic_simulation_full_y/.
set -euo pipefail
mirror=${1:?usage: build.sh MIRROR_GIT_DIR BUILD_DIR}
out=${2:?usage: build.sh MIRROR_GIT_DIR BUILD_DIR}
here=$(cd "$(dirname "$0")" && pwd)

# 1. Packages, Debian main only: ParMETIS itself is in non-free, so PT-Scotch's
#    ParMETIS interface stands in.
if [ "${SKIP_APT:-0}" != 1 ]; then
  apt-get install -y cmake g++ gfortran libboost-dev libboost-mpi-dev \
    libboost-random-dev libboost-filesystem-dev libboost-system-dev \
    libboost-serialization-dev libboost-program-options-dev petsc-dev \
    libglobalarrays-dev libarmci-mpi-dev libscotchparmetis-dev libmetis-dev patch
fi

# 2. Source, blob by blob (a snapshot may lack large data blobs, so git archive fails).
commit=$(git --git-dir="$mirror" rev-parse HEAD)
echo "GridPACK commit $commit"
mkdir -p "$out"
git --git-dir="$mirror" ls-tree -r HEAD src | while read -r mode type sha path; do
  [ "$type" = blob ] || continue
  [ "$mode" = 120000 ] && continue          # symlinks are recreated below
  mkdir -p "$out/$(dirname "$path")"
  git --git-dir="$mirror" cat-file blob "$sha" > "$out/$path" 2>/dev/null \
    || echo "missing blob: $path"
done
ln -sfn . "$out/src/gridpack"               # mode 120000 in the repository
echo "$commit" > "$out/GRIDPACK_COMMIT"

# 3. PT-Scotch's parmetis.h has the V3 API without idx_t and real_t.
for f in src/partition/parmetis/parmetis_graph_wrapper.hpp \
         src/partition/parmetis/parmetis_graph_partitioner_impl.cpp; do
  grep -q 'typedef int idx_t;' "$out/$f" || \
    sed -i '0,/#include <parmetis.h>/s//typedef int idx_t; typedef float real_t;\n#include <parmetis.h>/' "$out/$f"
done

# 4. dsf_main.cpp writes bus voltage trajectories (patch kept beside this script).
main_cpp="$out/src/applications/dynamic_simulation_full_y/dsf_main.cpp"
grep -q "safeshed patch" "$main_cpp" || patch -d "$out" -p1 < "$here/dsf_main_voltages.patch"
# 4b. acmotor.cpp writes every A/C motor record's states after each step to the file named
#     by $ACMOTOR_TRACE (tests/peer/gridpack/trace_motor.py); without it nothing changes.
motor_cpp="$out/src/applications/modules/dynamic_simulation_full_y/model_classes/acmotor.cpp"
grep -q "safeshed trace patch" "$motor_cpp" || patch -d "$out" -p1 < "$here/acmotor_trace.patch"

# 5. Configure and build only the application.
mkdir -p "$out/src/build"
cd "$out/src/build"
CC=gcc CXX=g++ CFLAGS=-pthread CXXFLAGS=-pthread cmake -D PETSC_DIR=/usr/lib/petsc \
  -D PARMETIS_DIR=/usr -D PARMETIS_INCLUDE_DIR=/usr/include/parmetis \
  -D GA_EXTRA_LIBS="-lscalapack-openmpi -llapack -lblas -lgfortran" \
  -D MPI_CXX_COMPILER=mpicxx -D MPI_C_COMPILER=mpicc -D MPIEXEC=mpiexec \
  -D MPIEXEC_MAX_NUMPROCS=2 -D USE_GLPK=OFF -D CMAKE_BUILD_TYPE=Release ..
LIBRARY_PATH=/usr/lib/x86_64-linux-gnu/hdf5/openmpi nice make -j2 dsf.x
ls -l applications/dynamic_simulation_full_y/dsf.x
