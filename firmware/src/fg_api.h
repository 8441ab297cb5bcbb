/*
 * fg_api.h - the public interface of the flight controller, shaped like an
 * FMI co-simulation slave: size/version queries, init(params), reset,
 * step (fixed dt from the parameters), get/set state as a byte blob.
 *
 * Lifecycle: allocate fg_instance_size() bytes (8-byte aligned) per vehicle,
 * fg_init once, then fg_step every params.dt seconds of simulated (or real)
 * time. Nothing reads a clock, allocates memory, does I/O or touches a global,
 * so N instances in one process are independent and a step depends only on
 * (instance state, vehicle state, command).
 *
 * Only the FG_API declarations below are exported from the library (it is compiled with hidden visibility;
 * fg_boundary.h). formation_gym/c_libraries.py checks fg_abi_version() and the size of every struct Python
 * mirrors (the *_size queries) when it loads the library.
 */
#ifndef FG_API_H
#define FG_API_H

#include <stddef.h>
#include <stdint.h>

#include "fg_boundary.h"
#include "fg_state.h"
#include "fg_types.h"

FG_API uint32_t fg_abi_version(void);
FG_API size_t fg_instance_size(void);
FG_API size_t fg_state_size(void);
FG_API size_t fg_params_size(void);
FG_API size_t fg_vehicle_state_size(void);
FG_API size_t fg_command_size(void);
FG_API size_t fg_output_size(void);
FG_API size_t fg_waypoint_size(void);
FG_API size_t fg_batch_size(void);

/* The first bad fg_param_field (non-finite, out of range, or a thrust_to_wrench
 * the mixer cannot invert), or FG_PARAM_NONE. */
FG_API int32_t fg_params_first_invalid(const fg_params *params);

/* Copy params into the instance, derive the mixer and reset. FG_ERR_PARAMS leaves
 * the instance uninitialised (fg_step then reports FG_STATUS_NOT_INITIALISED). */
FG_API int32_t fg_init(fg_instance *instance, const fg_params *params);

/* Back to power-on: disarmed, landed, no command, empty mission, time 0. */
FG_API int32_t fg_reset(fg_instance *instance);

/* One control period. Writes *output (rotor speed commands, rad/s, never NaN or
 * inf) and returns output->status (fg_status_flag bits). */
FG_API uint32_t fg_step(fg_instance *instance, const fg_vehicle_state *vehicle, const fg_command *command,
                        fg_output *output);

/* fg_step on n consecutive instances, vehicle states, commands and outputs, in
 * one call. Returns the OR of the n statuses. */
FG_API uint32_t fg_step_batch(int32_t n, fg_instance *instances, const fg_vehicle_state *vehicles,
                              const fg_command *commands, fg_output *outputs);

/* n instances with their command and output arrays, for fg_step_rows. */
typedef struct {
    int32_t n;
    fg_instance *instances;
    const fg_command *commands;
    fg_output *outputs;
    ptrdiff_t row_stride; /* doubles between two vehicles' state rows */
} fg_batch;

/* fg_step_batch from state rows whose first 13 doubles are an fg_vehicle_state (position, velocity,
 * quaternion, body rates; the world's packed states are laid out so, fg_boundary.h), each read in its row.
 * The world's C tick loop calls it as its controller hook: fg_step_rows(void *batch, const double *rows),
 * with `batch` an fg_batch. */
FG_API fg_controller_fn fg_step_rows;

/* Save/restore the whole mutable state (fg_state_size() bytes, a memcpy). fg_set_state restores only a
 * blob that fg_state_first_invalid accepts for the instance's params (FG_ERR_BLOB otherwise); a
 * refused blob leaves the instance unchanged. */
FG_API int32_t fg_get_state(const fg_instance *instance, void *blob, size_t size);
FG_API int32_t fg_set_state(fg_instance *instance, const void *blob, size_t size);

/* The first fg_state_field of *state that fg_set_state refuses on an instance initialised with
 * params (see fg_validate_state in fg_validate.h), or FG_STATE_NONE. A NULL argument gives
 * FG_STATE_ABI_VERSION. */
FG_API int32_t fg_state_first_invalid(const fg_state *state, const fg_params *params);

/* Replace the on-board mission (see fg_mission.h). A mission being flown
 * restarts at its first waypoint from the current reference. */
FG_API int32_t fg_upload_mission(fg_instance *instance, const fg_waypoint *waypoints, int32_t count,
                                 double acceptance_radius);

#endif /* FG_API_H */
