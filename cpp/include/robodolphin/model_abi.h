/* The C ABI of one generated model: what a model library built at run time
 * (robodolphin.models) exposes to the core.  Plain C, versioned.
 *
 * A model library exports one function, RD_MODEL_ENTRY_NAME, that returns a
 * pointer to a static rd_model_abi table.  The core (load_model_library in
 * cpp/src/model.cpp) refuses a table whose abi_version differs from
 * RD_MODEL_ABI_VERSION, whose struct_size is smaller than its own, or whose
 * definition hash is not the one expected for that link count.
 *
 * Increment RD_MODEL_ABI_VERSION whenever this table changes (a field added,
 * removed, reordered or retyped, or a function's contract changed): every
 * cached library is then rebuilt, since the version is part of the cache key.
 *
 * Array layouts (all flat, row-major, double):
 *   q[coords] = (x, y, theta_1..theta_N), u[coords] = (xdot, ydot, phidot_1..phidot_N),
 *   p[params] in the order of param_names, loads[loads] in the order of load_names,
 *   M[coords*coords], F[coords], pos/vel[2*points] in the order of point_names,
 *   sc[2*links] = (sin phi_i, cos phi_i), vh[2*links] = velocities of O1, H2..HN,
 *   Ma[coords*coords], Fa[coords]: the added mass's share of (M + Ma) u' = F + Fa.
 *
 * Version 2: the added-mass functions (and the ma_i parameters after the rigid bodies').
 */
#ifndef ROBODOLPHIN_MODEL_ABI_H
#define ROBODOLPHIN_MODEL_ABI_H

#define RD_MODEL_ABI_VERSION 2
/* The exported entry point: `const rd_model_abi* RD_MODEL_ENTRY(void)`. */
#define RD_MODEL_ENTRY robodolphin_model_abi_v2
#define RD_MODEL_ENTRY_NAME "robodolphin_model_abi_v2"

#ifdef __cplusplus
#define RD_ABI_NOEXCEPT noexcept
extern "C" {
#else
#define RD_ABI_NOEXCEPT
#endif

typedef struct rd_model_abi {
  int abi_version;  /* RD_MODEL_ABI_VERSION of the header the library was built with */
  int struct_size;  /* sizeof(rd_model_abi) in that build */
  int links;        /* N */
  int coords;       /* N + 2 */
  int params;       /* length of p */
  int loads;        /* length of loads: 3 per link (R_ix, R_iy at H_i, T_i), then N - 1 joint torques */
  int points;       /* named points: nose, O1, J1..JN, G2..GN, H2..HN */
  const char* definition_hash; /* sha256 of derive.model.model_definition(N) */
  const char* const* param_names;
  const char* const* load_names;
  const char* const* point_names;
  void (*mass_matrix)(const double* q, const double* p, double* M) RD_ABI_NOEXCEPT;
  void (*forcing)(const double* q, const double* u, const double* p, const double* loads,
                  double* F) RD_ABI_NOEXCEPT;
  void (*forcing_velocity)(const double* q, const double* u, const double* p, double* F) RD_ABI_NOEXCEPT;
  void (*positions)(const double* q, const double* p, double* pos) RD_ABI_NOEXCEPT;
  void (*velocities)(const double* q, const double* u, const double* p, double* vel) RD_ABI_NOEXCEPT;
  void (*kinematics_sc)(const double* q, const double* u, const double* p, double* sc,
                        double* vh) RD_ABI_NOEXCEPT;
  void (*mass_forcing_sc)(const double* sc, const double* u, const double* p, const double* loads,
                          double* M, double* F) RD_ABI_NOEXCEPT;
  void (*added_mass)(const double* q, const double* u, const double* p, double* Ma, double* Fa) RD_ABI_NOEXCEPT;
  void (*added_mass_sc)(const double* sc, const double* u, const double* p, double* Ma,
                        double* Fa) RD_ABI_NOEXCEPT;
} rd_model_abi;

/* The type of the exported entry point. */
typedef const rd_model_abi* (*rd_model_entry)(void);

#ifdef __cplusplus
}
#endif

#endif /* ROBODOLPHIN_MODEL_ABI_H */
