# trainer/distributed: the search's fitness spread over the ranks of an MPI job
# (cluster, rank protocol, distributed engine); part of fuzzyrl::trainer. Without MPI
# (not found at configure time) the same code builds as a single process.
target_sources(fuzzyrl_trainer PRIVATE cluster.cpp distributed_engine.cpp)
if(MPI_CXX_FOUND)
  target_sources(fuzzyrl_trainer PRIVATE mpi_transport.cpp)
  target_compile_definitions(fuzzyrl_trainer PRIVATE FUZZYRL_HAVE_MPI=1)
  target_link_libraries(fuzzyrl_trainer PRIVATE MPI::MPI_CXX)
endif()
