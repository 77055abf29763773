/* Private definition of the mesh handle, shared by the sf_mesh*.c files. */
#ifndef SHELLFRAG_SF_MESH_INTERNAL_H
#define SHELLFRAG_SF_MESH_INTERNAL_H
#include "shellfrag/sf_mesh.h"
#include "sf_internal.h"

/* Copy the caller's options over the defaults and validate every field. */
int sf__mesh_options_load(sf_mesh_options *out, const sf_mesh_options *user);

#endif
