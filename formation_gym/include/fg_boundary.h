/*
 * fg_boundary.h - what every C library of formation_gym shares with the others and with Python.
 *
 * setup.py puts this folder (formation_gym/include) on the include path of every C target: the firmware
 * (firmware/src), the world kernel and its tick loop (envs/world/src, envs/world/loop), the sensor estimator
 * (envs/sensors/src), the energy kernel (envs/energy/src) and the envs' step extension (envs/native). It holds
 * the only C copy of
 *   - FG_API, the export marker: every library is compiled with -fvisibility=hidden, so a function is
 *     visible to ctypes (or to another library) only when its declaration carries FG_API;
 *   - FG_CLONED_FOR, which compiles a hot function also for an instruction-set extension that changes no result;
 *   - the layout of the two kinds of state rows, widths and columns (Python: envs/world/backend.py, STATE_WIDTH
 *     and the column slices; envs/world/states.py, PACKED_WIDTH and STATE_FIELDS);
 *   - the types of the hooks the world's C tick loop calls (envs/world/loop/fg_tick_loop.c).
 *
 * Checked boundaries. Each ctypes library exports, beside its API, the queries formation_gym/c_libraries.py
 * checks when it loads the library: <prefix>_abi_version() (uint32_t, the library's own ABI version), one
 * <struct>_size() (size_t, sizeof) per struct that Python mirrors with ctypes and, in a library that indexes
 * state rows, <prefix>_raw_width() and <prefix>_packed_width() (size_t, the widths below as compiled). A
 * library whose answers differ from Python's mirrors is refused with a CLibraryError naming the library, the
 * query, both values and the rebuild command.
 *
 * Adding a library (as the sensor estimator, prefix fgs, was added): include this header; mark its API
 * declarations FG_API; define <prefix>_abi_version() and a <prefix>_<struct>_size() per mirrored struct beside the
 * API; a hook it provides is declared with the hook type (`FG_API fg_estimator_fn fgs_estimate;`, so the compiler
 * checks the provider against the loop; a new kind of hook gets its type here and a field and a set_... method in
 * the loop); add it to setup.py (ctypes_library); describe it once in Python as a
 * formation_gym.c_libraries.CLibrary (signatures, ABI version, struct mirrors) opened by open_c_library; and list
 * it in tests/test_c_boundaries.py, which compares every library's exported symbols with that description.
 */
#ifndef FG_BOUNDARY_H
#define FG_BOUNDARY_H

#include <stddef.h>
#include <stdint.h>

/* Marks a declaration as part of its library's exported API. */
#if defined(_WIN32)
#define FG_API __declspec(dllexport)
#else
#define FG_API __attribute__((visibility("default")))
#endif

/* FG_CLONED_FOR("fma"): the function is compiled twice on x86-64 Linux, also for CPUs with that instruction-set
 * extension, and the loader picks the one for the CPU (elsewhere it is compiled once). For extensions that change no
 * result: wider vectors (avx: each lane's operation is the same IEEE operation), or fma() as one instruction (fma:
 * the library's fma() is rounded once too). FP contraction stays off in both (setup.py). */
#if defined(__x86_64__) && defined(__linux__) && (defined(__GNUC__) || defined(__clang__))
#define FG_CLONED_FOR(extension) __attribute__((target_clones(extension, "default")))
#else
#define FG_CLONED_FOR(extension)
#endif

/* Doubles per raw backend row (envs/world/backend.py), and where each field starts in one: position m and
 * velocity m/s (world ENU), quaternion [x, y, z, w] body -> world, angular velocity rad/s (world), the
 * body -> world rotation matrix row-major. */
#define FG_RAW_WIDTH 22
#define FG_RAW_POSITION 0
#define FG_RAW_VELOCITY 3
#define FG_RAW_QUATERNION 6
#define FG_RAW_ANGULAR_VELOCITY 10
#define FG_RAW_ROTATION 13

/* Doubles per packed vehicle-state row (envs/world/states.py PACKED_WIDTH), and where each field starts in one
 * (states.py STATE_FIELDS): position m, velocity m/s (world ENU), quaternion [x, y, z, w], body rates rad/s
 * (FLU) - these first FG_PACKED_ROTOR_SPEEDS doubles are the firmware's fg_vehicle_state, field for field -,
 * rotor speeds rad/s, rotor thrusts N, airspeed m/s (body FLU). */
#define FG_PACKED_WIDTH 24
#define FG_PACKED_POSITION 0
#define FG_PACKED_VELOCITY 3
#define FG_PACKED_QUATERNION 6
#define FG_PACKED_BODY_RATES 10
#define FG_PACKED_ROTOR_SPEEDS 13
#define FG_PACKED_ROTOR_THRUSTS 17
#define FG_PACKED_AIRSPEED_BODY 21

/* Both rows start with position, velocity and quaternion in the same columns, so one copy of the first
 * FG_ROWS_SHARED_HEAD doubles moves them. */
#define FG_ROWS_SHARED_HEAD FG_RAW_ANGULAR_VELOCITY
#if FG_RAW_POSITION != FG_PACKED_POSITION || FG_RAW_VELOCITY != FG_PACKED_VELOCITY || \
    FG_RAW_QUATERNION != FG_PACKED_QUATERNION || FG_RAW_ANGULAR_VELOCITY != FG_PACKED_BODY_RATES
#error "the raw and packed rows must share their first columns (fg_world.c copies them at once)"
#endif

/* The hooks of the world's C tick loop. Each is a function with a context pointer that the loop passes back
 * unchanged; rows are the n packed state rows (FG_PACKED_WIDTH doubles each) of the world's vehicles.
 * These are function types, so a provider declares its hook with one (`FG_API fg_controller_fn fg_step_rows;`)
 * and the compiler checks its definition against what the loop calls. */

/* Before each tick, ahead of the controller: write into `estimates` (n rows of FG_PACKED_WIDTH doubles) what the
 * controller reads instead of the true rows `rows`: each estimate row is its true row with the first
 * FG_PACKED_ROTOR_SPEEDS doubles (position, velocity, quaternion, body rates) replaced by the estimate (the sensor
 * estimator's fgs_estimate). The loop then calls the controller on `estimates`. */
typedef void fg_estimator_fn(void *context, const double *rows, double *estimates);

/* Before each tick: write the rotor speed commands the tick flies, into the rows the loop was given with the
 * hook; returns status bits (the firmware's fg_status_flag), which the loop does not read. */
typedef uint32_t fg_controller_fn(void *context, const double *rows);

/* After each tick: account it; returns -1, or the index of the first entry it refused (a non-finite power:
 * the loop ends the run after that tick and reports the index). */
typedef int fg_observer_fn(void *context, const double *rows);

#endif /* FG_BOUNDARY_H */
