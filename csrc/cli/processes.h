/*
 * The processes an animrad run is one of: the ranks of an MPI job (processes_mpi.c, built with
 * -DANIMRAD_MPI=ON and started by mpirun) or this process alone (processes_alone.c). Every process
 * reads the scene and solves its share (animrad_experimental.h, animrad_distribution); the first
 * prints and writes the outputs.
 */
#ifndef ANIMRAD_CLI_PROCESSES_H
#define ANIMRAD_CLI_PROCESSES_H

#include "animrad_experimental.h"

/* Joins the job (may consume launcher arguments). False, with a message on stderr, on failure. */
int processes_start(int *argc, char ***argv);
/* The exchanges for animrad_experimental_options.distribution: NULL when this process is alone. */
const animrad_distribution *processes_distribution(void);
/* This process's rank: 0 alone. */
uint32_t processes_rank(void);
/* What the exchanges cost this process so far: calls, bytes they delivered (an allgather's whole
 * buffer, a broadcast's data) and seconds spent in them. Zero alone. */
typedef struct processes_traffic {
    uint64_t calls, bytes;
    double seconds;
} processes_traffic;
processes_traffic processes_traffic_so_far(void);
/* Leaves the job; returns status unchanged. */
int processes_finish(int status);

#endif
