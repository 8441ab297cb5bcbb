/*
 * fg_controller.h - the thesis cascaded PD controller (thesis ch. 4,
 * thesis Algorithm 2), exactly as written:
 *
 *   u_F = m g + m (z''_d + K_dz (z'_d - z') + K_pz (z_d - z))
 *   x''_c = x''_d + K_dx (x'_d - x') + K_px (x_d - x), likewise y''_c
 *   phi_c = (x''_c sin psi_d - y''_c cos psi_d) / g
 *   theta_c = (x''_c cos psi_d + y''_c sin psi_d) / g,  phi'_c = theta'_c = 0
 *   u_M = [Ixx (K_dphi (phi'_c - phi') + K_pphi (phi_c - phi)),
 *          Iyy (K_dtheta (theta'_c - theta') + K_ptheta (theta_c - theta)),
 *          Izz (psi''_d + K_dpsi (psi'_d - psi') + K_ppsi wrap(psi_d - psi))]
 *
 * Two additions, both limits: the yaw error is wrapped to [-pi, pi), and the
 * commanded (phi_c, theta_c) is scaled to a norm of at most params.max_tilt
 * (the thesis small-angle law asks for tilts above 1 rad on a 1 m step).
 */
#ifndef FG_CONTROLLER_H
#define FG_CONTROLLER_H

#include <stdint.h>

#include "fg_memo.h"
#include "fg_path.h"
#include "fg_types.h"

/* Which loops a setpoint closes. */
typedef enum {
    FG_SETPOINT_MOTORS = 0,   /* rotor_speeds straight to the motors */
    FG_SETPOINT_ATTITUDE = 1, /* thrust + roll, pitch, reference.yaw */
    FG_SETPOINT_ALTITUDE = 2, /* reference z (with z', z'') + roll, pitch, reference.yaw */
    FG_SETPOINT_POSITION = 3  /* the full cascade on reference */
} fg_setpoint_kind;

typedef struct {
    int32_t kind;                  /* fg_setpoint_kind */
    const fg_reference *reference; /* the mode's reference (the instance's state.reference), world ENU, rad */
    double thrust;                 /* N */
    double roll;                   /* phi_c, rad */
    double pitch;                  /* theta_c, rad */
    double rotor_speeds[4];        /* rad/s */
} fg_setpoint;

/* u_F (N) and u_M (body FLU, N m) for a non-MOTORS setpoint. euler and
 * euler_rates are the measured Z-X-Y angles (rad) and their rates (rad/s);
 * yaw_trig remembers sin and cos of psi_d between steps.
 * Returns FG_STATUS_TILT_LIMITED if (phi_c, theta_c) was clipped, else 0. */
uint32_t fg_controller_update(const fg_params *params, const fg_setpoint *setpoint, const fg_vehicle_state *state,
                              const double euler[3], const double euler_rates[3], fg_sincos_memo *yaw_trig,
                              double *thrust, double moments[3]);

#endif /* FG_CONTROLLER_H */
