/* Electro-hydraulic velocity servo (book Example 1.4, eq. 1.47; plants.md section 2), shared
 * FMU core.
 *
 *   x1' = (1/Jt) (-Bm x1 + qm x2 - qm Cf Ps)
 *   x2' = (2 beta_e / V0) (-qm x1 - Cim x2 + Cd W x3 sqrt((Ps - x2) / rho))
 *   x3' = (1/Tr) (-x3 + (Kr/Kq) u)
 *
 * x1 = hydro-motor angular velocity [rad/s], x2 = load pressure differential [Pa], x3 = valve
 * displacement [m], u = valve voltage [V]. Every coefficient is Table 1.3's (the printed
 * numeric f(x) of 1.48 disagrees with the table: plants.md). The orifice flow needs Ps > x2;
 * at or beyond the supply pressure it is taken as 0 (guard, the model says nothing there).
 * doStep integrates with RK4 (smfc_plant.h), u held.
 */
#define SMFC_PLANT_STATE SMFC_IDX_x1
#define SMFC_PLANT_INITIAL SMFC_IDX_x1_0
#define SMFC_PLANT_N_STATES 3
#include "smfc_plant.h"

static void plant_deriv(const ModelData *m, double t, const double *x, double *dx)
{
    const double *v = m->v;
    double qm = v[SMFC_IDX_qm];
    double head = v[SMFC_IDX_Ps] - x[1];
    double orifice = head > 0.0 ? sqrt(head / v[SMFC_IDX_rho]) : 0.0; /* sqrt((Ps - x2)/rho) */
    double flow = v[SMFC_IDX_Cd] * v[SMFC_IDX_W] * x[2] * orifice;
    (void)t; /* time-invariant */
    dx[0] = (-v[SMFC_IDX_Bm] * x[0] + qm * x[1] - qm * v[SMFC_IDX_Cf] * v[SMFC_IDX_Ps])
            / v[SMFC_IDX_Jt];                                                         /* (1.47) */
    dx[1] = 2.0 * v[SMFC_IDX_beta_e] / v[SMFC_IDX_V0]
            * (-qm * x[0] - v[SMFC_IDX_Cim] * x[1] + flow);
    dx[2] = (-x[2] + v[SMFC_IDX_Kr] / v[SMFC_IDX_Kq] * v[SMFC_IDX_u]) / v[SMFC_IDX_Tr];
}
