/* The host link's line protocol, shared by both boards (C99, <stdint.h> only).
 *
 * board_sil.c speaks it over stdin/stdout with the simulator, board_khepera.c
 * over the robot's serial line with `fuzzyc tether`: one parser and one
 * formatter, so the robot reads its host's commands exactly as the firmware in
 * the simulator's loop was tested to.  No libc: the onboard build links only
 * the BIOS.  The lines themselves are listed in board_sil.c.
 */
#ifndef HOSTLINK_H
#define HOSTLINK_H

#include <stdint.h>

#include "board.h"

#define HOSTLINK_LINE 320       /* longest line with its newline and '\0': a 16-point path, the
                                   exploration settings, a controller trace of 40 values */
#define HOSTLINK_EVENT_LINE 64  /* room for an event line (E and four 32-bit values, I and eight 16-bit) */
#define HOSTLINK_WORDS 48       /* the queue, in int32 words: a command takes 2 + its values, so
                                   the start pose (5), settings (6) and a 16-point path (35) fit */

enum hostlink_status {
    HOSTLINK_QUEUED = 0,        /* a command, queued for board_command */
    HOSTLINK_OTHER = 1,         /* not a command letter: the board's own line (S, Q, g) */
    HOSTLINK_MORE = 2,          /* hostlink_byte: the line goes on */
    HOSTLINK_BAD_LINE = -1,     /* not integers after the letter, or one out of 32 bits */
    HOSTLINK_BAD_COUNT = -2,    /* the wrong number of values for its letter */
    HOSTLINK_BAD_PATH = -3,     /* a path of no point or more than BOARD_MAX_POINTS */
    HOSTLINK_FULL = -4,         /* the queue has no room for it */
    HOSTLINK_TOO_LONG = -5      /* a line longer than HOSTLINK_LINE */
};

void hostlink_reset(void);
/* The integers after line's letter into out (at most max): how many, or HOSTLINK_BAD_LINE.
   Each is -2^31 .. 2^32 - 1; values from 2^31 up wrap (a heading is a binary angle). */
int32_t hostlink_numbers(const char *line, int32_t *out, int32_t max);
/* One character of the host's byte stream: at a line's end ('\n' or '\r'), its command queued
   or why not; HOSTLINK_MORE before.  Empty lines are skipped. */
int32_t hostlink_byte(char c);
/* A whole line (ended by '\n', '\r' or '\0'), through hostlink_byte. */
int32_t hostlink_line(const char *line);
/* The first character of the line that ended last (a board's own lines: Q). */
char hostlink_letter(void);
/* Commands queued and not yet taken. */
int32_t hostlink_waiting(void);
/* 1 and the oldest queued command in *cmd, else 0. */
int hostlink_command(board_command_t *cmd);
/* A line, with its newline and a '\0', into buf of size bytes (cut short if it does not fit):
   its length.  HOSTLINK_EVENT_LINE holds any event, side, speeds or readings line. */
int32_t hostlink_event(char *buf, int32_t size, int32_t event, int32_t x, int32_t y, uint32_t heading);
int32_t hostlink_side(char *buf, int32_t size, int32_t length, int32_t turn, int32_t side_heading);
int32_t hostlink_speeds(char *buf, int32_t size, int16_t left, int16_t right);
int32_t hostlink_readings(char *buf, int32_t size, const int16_t ir[BOARD_N_IR]);
int32_t hostlink_trace(char *buf, int32_t size, const int16_t *in, int32_t n_in, const int16_t *out,
                       int32_t n_out);

#endif /* HOSTLINK_H */
