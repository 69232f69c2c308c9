# hypre (Debian's libhypre-dev, built against OpenMPI: libopenmpi-dev), an optional dependency: its
# Struct-interface multigrid (PFMG, SMG) is the gas pressure-correction solver `pfmg`/`smg`
# (src/fluid/linear/struct_multigrid.hpp). Sets BEDMIX_HYPRE_BUILD and the imported target
# bedmix::hypre (hypre and MPI). Without hypre the rest of bedmix builds as before, those solver
# names answer with an input error, their tests skip, and this says what to install.
set(BEDMIX_HYPRE_BUILD OFF)
if(NOT BEDMIX_HYPRE)
  message(STATUS "bedmix: hypre not used (BEDMIX_HYPRE=OFF): the pressure solvers pfmg and smg are not built in")
  return()
endif()
# Debian ships no pkg-config file for hypre: its headers are in /usr/include/hypre.
find_path(HYPRE_INCLUDE_DIR HYPRE_struct_ls.h PATH_SUFFIXES hypre)
find_library(HYPRE_LIBRARY NAMES HYPRE)
set(MPI_CXX_SKIP_MPICXX ON)  # the MPI-2 C++ bindings (removed from the standard) are not wanted
find_package(MPI COMPONENTS CXX QUIET)
if(NOT (HYPRE_INCLUDE_DIR AND HYPRE_LIBRARY AND MPI_CXX_FOUND))
  message(WARNING "bedmix: hypre or MPI not found (HYPRE_struct_ls.h: ${HYPRE_INCLUDE_DIR}, libHYPRE: ${HYPRE_LIBRARY}, "
                  "MPI: ${MPI_CXX_FOUND}): the multigrid pressure solvers pfmg and smg are not built in. Install the "
                  "Debian packages libhypre-dev libopenmpi-dev (bash scripts/setup.sh does) and configure again.")
  return()
endif()
add_library(bedmix_hypre INTERFACE)
add_library(bedmix::hypre ALIAS bedmix_hypre)
# SYSTEM: OpenMPI's mpi.h defines MPI_COMM_SELF with a C cast, which -Wold-style-cast would reject.
target_include_directories(bedmix_hypre SYSTEM INTERFACE ${HYPRE_INCLUDE_DIR})
target_link_libraries(bedmix_hypre INTERFACE ${HYPRE_LIBRARY} MPI::MPI_CXX)
set(BEDMIX_HYPRE_BUILD ON)
message(STATUS "bedmix: hypre found (${HYPRE_LIBRARY}, MPI ${MPI_CXX_VERSION}): pressure solvers pfmg and smg built in")
