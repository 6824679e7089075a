/* Round trips of an n-byte message between ranks 0 and 1: half a round trip's time. */
#include <mpi.h>
#include <stdio.h>
#include <stdlib.h>
int main(int argc, char **argv) {
  MPI_Init(&argc, &argv);
  int rank; MPI_Comm_rank(MPI_COMM_WORLD, &rank);
  int sizes[] = {8, 4096, 65536, 163840, 1048576};
  for (int s = 0; s < 5; s++) {
    int n = sizes[s], reps = n > 100000 ? 200 : 2000;
    char *buf = calloc(n, 1);
    MPI_Barrier(MPI_COMM_WORLD);
    double t0 = MPI_Wtime();
    for (int i = 0; i < reps; i++) {
      if (rank == 0) { MPI_Send(buf, n, MPI_BYTE, 1, 0, MPI_COMM_WORLD); MPI_Recv(buf, n, MPI_BYTE, 1, 0, MPI_COMM_WORLD, MPI_STATUS_IGNORE); }
      else { MPI_Recv(buf, n, MPI_BYTE, 0, 0, MPI_COMM_WORLD, MPI_STATUS_IGNORE); MPI_Send(buf, n, MPI_BYTE, 0, 0, MPI_COMM_WORLD); }
    }
    double one = (MPI_Wtime() - t0) / reps / 2;
    if (rank == 0) printf("%8d bytes: %9.1f us one way, %8.1f MB/s\n", n, one * 1e6, n / one / 1e6);
    free(buf);
  }
  MPI_Finalize();
  return 0;
}
