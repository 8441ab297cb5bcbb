/* The analytic backend's rigid-body model of n identical quads (envs/world/analytic_backend.py documents the
 * equations): per substep one classical Runge-Kutta (RK4) step of the Newton-Euler equations under a body force and
 * torque held over the step, the quaternion renormalised, an inelastic ground floor, and the contacts with the
 * ground, the obstacles and the other vehicles, detected on the vehicle's collision cylinder and not resolved.
 * Part of the world kernel (compiled once, into the tick loop's extension; fg_world.h): the loop calls these
 * functions directly, Python sets the two structs (their sizes are checked at load).
 *
 * SI units; world ENU, body FLU; quaternions [x, y, z, w] body -> world. A body's state is FGW_BODY_WIDTH doubles:
 * position, velocity (world), quaternion, body rates (FLU). The bodies are held in blocks of FGW_RIGID_BLOCK,
 * transposed, so that each RK4 operation takes a block's bodies at once in vector instructions with no copy in or
 * out: body i is lane i % FGW_RIGID_BLOCK of block i / FGW_RIGID_BLOCK, and field k of lane b of a block is its
 * double k * FGW_RIGID_BLOCK + b; the lanes of the last block past n hold a body at rest, never read. Python
 * allocates fgw_rigid_bodies_length(n) doubles and writes them only through fgw_rigid_clear and fgw_rigid_place.
 * No allocation, statics, globals or I/O.
 */
#ifndef FG_RIGID_H
#define FG_RIGID_H

#include <stddef.h>
#include <stdint.h>

#include "fg_boundary.h"

/* Doubles per body state, and where each field starts in one. */
#define FGW_BODY_WIDTH 13
#define FGW_BODY_POSITION 0
#define FGW_BODY_VELOCITY 3
#define FGW_BODY_QUATERNION 6
#define FGW_BODY_RATES 10

/* Bodies per block of the body storage (above). */
#define FGW_RIGID_BLOCK 8

/* Contact kind codes (envs/world/tick_loop.py KIND_CODES) and obstacle shape codes (analytic_backend.py). */
enum { FGW_CONTACT_GROUND = 0, FGW_CONTACT_OBSTACLE = 1, FGW_CONTACT_VEHICLE = 2 };
enum { FGW_BOX = 0, FGW_CYLINDER = 1, FGW_SPHERE = 2 };

/* What every vehicle shares. */
typedef struct {
    double mass;             /* kg */
    double inertia[3];       /* principal moments about body x, y, z, kg m^2 */
    double gravity;          /* m/s^2, along -z */
    double dt;               /* substep, s */
    double radius;           /* collision cylinder radius, m */
    double half_height;      /* half the cylinder's height, m: the centre's height resting on the ground */
    int32_t ground;          /* a ground plane at z = 0 */
    int32_t vehicle_contacts; /* report contacts between vehicles */
} fgw_rigid_params;

/* A static obstacle. data: box lower x, y, z, upper x, y, z; cylinder (upright) centre x, y, radius, z_min, z_max;
 * sphere centre x, y, z, radius; m. */
typedef struct {
    int32_t shape; /* FGW_BOX, FGW_CYLINDER or FGW_SPHERE */
    int32_t reserved;
    double data[6];
} fgw_obstacle;

/* The struct sizes Python checks (world kernel layout queries). */
FG_API size_t fgw_rigid_params_size(void);
FG_API size_t fgw_obstacle_size(void);

/* Doubles that the storage of n bodies takes (whole blocks). */
FG_API size_t fgw_rigid_bodies_length(int n);

/* Every lane of the storage of n bodies at rest at the origin, unrotated. */
FG_API void fgw_rigid_clear(int n, double *bodies);

/* The count bodies indices[0 .. count - 1] (each in [0, n)) at rest at positions (count x 3, m) with quaternions
 * (count x 4); the others untouched. */
FG_API void fgw_rigid_place(int n, double *bodies, int count, const int64_t *indices, const double *positions,
                            const double *quaternions);

/* One RK4 substep of every body under the body force (n x 3, N) and torque (n x 3, N m), then the quaternion
 * renormalised and, with a ground, the floor: a centre below half_height is put at half_height and, if it was
 * moving down, its velocity is zeroed (rates and attitude are untouched). With raw (else NULL), the stepped bodies'
 * raw rows, as fgw_rigid_read writes them, from each block just stepped. */
void fgw_rigid_step(const fgw_rigid_params *params, int n, double *bodies, const double *force, const double *torque,
                    double *raw);

/* The raw backend rows (n x FG_RAW_WIDTH) of the bodies: position, velocity, quaternion, world angular velocity
 * R w_b, rotation matrix R (the unit-quaternion formula). */
void fgw_rigid_read(int n, const double *bodies, double *raw);

/* Vehicle i's contacts after a substep, in this order: the ground (centre at most half_height + 1e-9 m up), every
 * obstacle its cylinder touches (index order), every other vehicle of its group whose cylinder overlaps its own
 * (index order; only with vehicle_contacts). The n vehicles are in groups of group_size (which divides n): vehicle
 * i is in group i / group_size, and vehicles of different groups never touch. Writes kind codes to kinds and the
 * other's index (-1 for the ground) to others (room for 1 + obstacle_count + group_size entries); returns the
 * count. */
int fgw_rigid_contacts(const fgw_rigid_params *params, int n, int group_size, const double *bodies, int i,
                       const fgw_obstacle *obstacles, int obstacle_count, int *kinds, int *others);

#endif
