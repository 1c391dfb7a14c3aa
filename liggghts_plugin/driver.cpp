#include "driver.h"

#include <mpi.h>
#include <signal.h>

#include <cstring>

#include "input.h"
#include "lammps.h"
#include "signal_handling.h"

namespace liggghts_hybrid {

int run_liggghts(int argc, char **argv, const StyleTable &styles) {
  // Same signal handling as stock LIGGGHTS 3.8: SIGINT/SIGTERM request a clean stop, SIGUSR1 a restart.
  struct sigaction int_action, usr1_action;
  std::memset(&int_action, 0, sizeof(int_action));
  std::memset(&usr1_action, 0, sizeof(usr1_action));
  int_action.sa_handler = LAMMPS_NS::SignalHandler::int_handler;
  sigaction(SIGINT, &int_action, nullptr);
  sigaction(SIGTERM, &int_action, nullptr);
  usr1_action.sa_handler = LAMMPS_NS::SignalHandler::usr1_handler;
  sigaction(SIGUSR1, &usr1_action, nullptr);

  MPI_Init(&argc, &argv);
  auto *lmp = new LAMMPS_NS::LAMMPS(argc, argv, MPI_COMM_WORLD);
  styles.install(lmp);
  lmp->input->file();
  delete lmp;
  MPI_Finalize();
  return 0;
}

}  // namespace liggghts_hybrid
