/*
 * fg_state.h - one controller instance: fixed parameters plus all mutable
 * state, in one struct. No globals: any number of instances can live in one
 * process. fg_get_state/fg_set_state copy `state` byte for byte (fg_set_state only a blob that
 * fg_validate_state accepts). fg_state and its parts are mirrored by State in
 * formation_gym/firmware/abi.py; change one, change both and bump FG_ABI_VERSION.
 */
#ifndef FG_STATE_H
#define FG_STATE_H

#include <stdint.h>

#include "fg_detect.h"
#include "fg_failsafe.h"
#include "fg_memo.h"
#include "fg_mission.h"
#include "fg_mixer.h"
#include "fg_path.h"
#include "fg_rth.h"
#include "fg_types.h"

/* Marks an instance on which fg_init succeeded. */
#define FG_INSTANCE_MAGIC 0x46474657u /* "FGFW" */

typedef struct {
    uint64_t tick;            /* steps since fg_reset */
    uint32_t abi_version;     /* FG_ABI_VERSION, checked by fg_set_state */
    int32_t mode;             /* active fg_mode */
    int32_t armed;
    int32_t failsafe;         /* the link-loss failsafe put us in RTH */
    fg_command command;       /* active (last fresh, valid) command */
    fg_reference reference;   /* what the position loops track now */
    fg_path path;             /* current mission/RTH leg */
    fg_mission mission;
    fg_rth rth;
    fg_link link;
    fg_detector detector;
    fg_output last_output;    /* repeated while the vehicle state is invalid */
} fg_state;

typedef struct {
    uint32_t magic;           /* FG_INSTANCE_MAGIC after a successful fg_init */
    uint32_t reserved;        /* always 0 */
    fg_params params;         /* read-only after fg_init */
    fg_mixer mixer;           /* derived from params by fg_init */
    double crash_tilt_cosine; /* cos(params.crash_tilt), by fg_init: the crash detector's bound on the tilt cosine */
    fg_sincos_memo yaw_trig;  /* sin, cos of the yaw reference (fg_memo.h): it moves only while a yaw is commanded */
    fg_velocity_memo velocity_command; /* VELOCITY mode's clipped command (fg_memo.h): new only with a packet */
    fg_state state;
} fg_instance;

#endif /* FG_STATE_H */
