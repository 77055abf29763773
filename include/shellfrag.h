/**
 * @file shellfrag.h
 * @brief Umbrella header of libshellfrag: includes every public module header.
 *
 * Thread safety: see shellfrag/sf_common.h for the library-wide thread contract.
 */
#ifndef SHELLFRAG_H
#define SHELLFRAG_H
#include "shellfrag/sf_common.h"
#include "shellfrag/sf_mesh.h"
#include "shellfrag/sf_sim.h"
#include "shellfrag/sf_breakup.h"
#include "shellfrag/sf_frags.h"
#include "shellfrag/sf_stats.h"
#include "shellfrag/sf_ensemble.h"
#include "shellfrag/sf_sweep.h"
#include "shellfrag/sf_image.h"
#endif /* SHELLFRAG_H */
