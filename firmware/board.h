/* The board interface a robot program is written against (C99, <stdint.h> only).
 *
 * Two boards implement it: board_khepera.c, over the K-Team Khepera BIOS, and
 * board_sil.c, over stdin/stdout lines, so that the very program that is
 * flashed runs in the simulator's loop (fuzzyc simulate --firmware).  Integers
 * only, no heap: the 68331 has no FPU and the program owns all its memory.
 *
 * Units are the robot's own: IR readings 0 .. 1023, wheel counters in pulses
 * (12 per mm), wheel speeds in 1/100 Khepera speed units (1 unit = 8 mm/s):
 * the generated controllers' raw left/right outputs, passed on unchanged so
 * that the simulator applies exactly what the controller asked for; the
 * khepera board rounds them to the whole units the motor controller takes.
 */
#ifndef BOARD_H
#define BOARD_H

#include <stdint.h>

#define BOARD_N_IR 8
#define BOARD_PERIOD_MS 50
#define BOARD_MAX_POINTS 16     /* subgoals in one path from the host */

/* What the host can tell the program between two periods. */
enum board_command_kind {
    BOARD_CMD_NONE = 0,
    BOARD_CMD_POSE,     /* start pose: x, y (1/16 mm), heading (value[2], 2^32 per turn) */
    BOARD_CMD_PATH,     /* a path: count points (x, y in 1/16 mm), the first is where it starts */
    BOARD_CMD_CONFIG,   /* task settings: subgoal radius, goal radius (1/16 mm), Replan threshold
                           (raw), Replan steps */
    BOARD_CMD_MODE,     /* exploration: mode value[0] */
    BOARD_CMD_DROP,     /* exploration: drop what the gripper holds: value[0] 0 = here, else turn by
                           that much first (right - left pulses, > 0 counter-clockwise) to face
                           the room the host found; value[1] the object's centre ahead (1/16 mm) */
    BOARD_CMD_EXPLORE   /* exploration: the settings (firmware/exploration.c.j2, enum setting) */
};

typedef struct {
    int32_t kind;
    int32_t count;                          /* points in a BOARD_CMD_PATH */
    int32_t value[2 * BOARD_MAX_POINTS];
} board_command_t;

/* What the program tells the host. */
enum board_event {
    BOARD_EVENT_GOAL = 1,       /* goal reached: value = 0 */
    BOARD_EVENT_REPLAN = 2,     /* Replan stayed high: the host answers with a BOARD_CMD_PATH */
    BOARD_EVENT_STALL = 3,      /* every output at its default for a second */
    BOARD_EVENT_GRASP = 4,
    BOARD_EVENT_DROP = 5,
    BOARD_EVENT_FOLLOW = 6,     /* exploration: started following an outline */
    BOARD_EVENT_SIDE = 7,       /* a side measured (board_report_side) */
    BOARD_EVENT_REJECT = 8,     /* the outline is too big: turn away */
    BOARD_EVENT_LOST = 9,       /* the outline was lost */
    BOARD_EVENT_KNOWN = 10,     /* the size of an object put down already: leave it */
    BOARD_EVENT_GUARD = 11,     /* the front reflex turned the robot on the spot */
    BOARD_EVENT_DONE = 12,      /* the task is done: the robot stops */
    BOARD_EVENT_OVERFLOW = 13,  /* the side history was full: its oldest sample dropped */
    BOARD_EVENT_READY = 14,     /* the khepera board listens: the host may send its commands */
    BOARD_EVENT_BAD_LINE = 15,  /* the khepera board dropped a line: x = hostlink status, y = its
                                   letter (the sil board exits instead) */
    BOARD_EVENT_CIRCLING = 16,  /* navigation: the heading turned CIRCLE_TURN on one segment; like
                                   a Replan, with its readings, the host answers with a path */
    BOARD_EVENT_STALL_REPLAN = 17   /* navigation: no rule fired for STALL_REPLAN periods in a row;
                                       like a Replan, with its readings, answered with a path */
};

void board_init(void);
/* Wait for the next control period (every BOARD_PERIOD_MS); 0 when the program is to stop. */
int board_wait_period(void);
/* Milliseconds since board_init. */
uint32_t board_ticks(void);
void board_read_ir(int16_t ir[BOARD_N_IR]);
void board_read_counters(int32_t pulses[2]);            /* left, right */
void board_set_speeds(int16_t left, int16_t right);    /* 1/100 Khepera units */
/* 1 and the command in *cmd when the host sent one (oldest first), else 0. */
int board_command(board_command_t *cmd);
/* An event for the host, with the pose (1/16 mm, 2^32 per turn) it happened at. */
void board_report(int32_t event, int32_t x, int32_t y, uint32_t heading);
/* The eight IR readings of this period, sent after a BOARD_EVENT_REPLAN, BOARD_EVENT_CIRCLING or
   BOARD_EVENT_STALL_REPLAN: the host marks what they see as the dead end to plan round
   (fuzzyc/sim/dead_end.py). */
void board_report_readings(const int16_t ir[BOARD_N_IR]);
/* A side of the outline measured: its length (0.1 mm), the turn of the corner
   that ended it and the side's heading (both in halves of right - left pulses). */
void board_report_side(int32_t length, int32_t turn, int32_t side_heading);
/* The gripper: close it on what is in front; 1 when it holds an object. */
int board_grasp(void);
/* The gripper: put the object down in front and open. */
void board_release(void);
/* The controller's raw inputs and outputs of this period (the SIL board sends them to the host,
   which checks them against the generated Python module; on the robot it does nothing). */
void board_trace(const int16_t *in, int32_t n_in, const int16_t *out, int32_t n_out);

/* The robot program, which the board starts (a BIOS task on the robot, main() on the SIL board). */
void program_run(void);

#endif /* BOARD_H */
