/* The software-in-the-loop board: board.h over stdin/stdout lines.
 *
 * The simulator (fuzzyc/sim/sil.py) is the robot's world: each period it sends
 * the readings and counters and applies the speeds that come back.  One line
 * per message, integers in decimal, separated by spaces:
 *
 *   host -> firmware                       firmware -> host
 *   P x y heading       start pose         O n_in in... n_out out...  controller I/O
 *   C sr gr thr steps   task settings      E event x y heading        an event
 *   W n x1 y1 .. xn yn  a path             V left right               speeds; ends a period
 *                                          I ir0 .. ir7       the readings, after E 2 (Replan)
 *   M mode   D turn reach (drop)   Q (stop)
 *   X v0 .. v19         exploration settings
 *   S ir0 .. ir7 left right                one period: readings and counters
 *                                          G                 close the gripper: the host
 *   g held              its answer                           answers at once
 *                                          R                 open it: the object is down
 *
 * Commands are queued until the program asks for them (board_command), as the
 * khepera board's serial handler does; both parse and format every line with
 * hostlink.c.  A malformed or unknown line stops the program with exit code 3
 * and a message on stderr, which the host reports.
 */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "board.h"
#include "hostlink.h"

static int16_t readings[BOARD_N_IR];
static int32_t counters[2];
static uint32_t periods;

static void fail(const char *what, const char *line)
{
    (void)fprintf(stderr, "sil board: %s: %s\n", what, line);
    exit(3);
}

/* What a hostlink status means, for the message (only this board prints one: the khepera board
   reports the number, and its ROM keeps no strings). */
static const char *reason(int32_t status)
{
    switch (status) {
    case HOSTLINK_BAD_LINE: return "bad line";
    case HOSTLINK_BAD_COUNT: return "wrong number of values";
    case HOSTLINK_BAD_PATH: return "bad path";
    case HOSTLINK_FULL: return "too many commands in one period";
    case HOSTLINK_TOO_LONG: return "line too long";
    default: return "unknown line";
    }
}

static void put(const char *line)
{
    (void)fputs(line, stdout);
}

int main(void)
{
    program_run();
    return 0;
}

void board_init(void)
{
    periods = 0;
    hostlink_reset();
}

int board_wait_period(void)
{
    char line[HOSTLINK_LINE];
    (void)fflush(stdout);
    while (fgets(line, sizeof line, stdin) != NULL) {
        int32_t v[BOARD_N_IR + 2];
        int32_t status;
        int k;
        if ((strchr(line, '\n') == NULL) && (strlen(line) == ((sizeof line) - 1u))) {
            fail(reason(HOSTLINK_TOO_LONG), line);
        }
        status = hostlink_line(line);
        if (status < 0) {
            fail(reason(status), line);
        }
        if (status == HOSTLINK_QUEUED) {
            continue;
        }
        if (line[0] == 'Q') {
            return 0;
        }
        if (line[0] != 'S') {
            fail("unknown line", line);
        }
        if (hostlink_numbers(line, v, BOARD_N_IR + 2) != (BOARD_N_IR + 2)) {
            fail("wrong number of values", line);
        }
        for (k = 0; k < BOARD_N_IR; ++k) {
            readings[k] = (int16_t)((v[k] < 0) ? 0 : ((v[k] > 1023) ? 1023 : v[k]));
        }
        counters[0] = v[BOARD_N_IR];
        counters[1] = v[BOARD_N_IR + 1];
        ++periods;
        return 1;
    }
    return 0;
}

uint32_t board_ticks(void)
{
    return periods * BOARD_PERIOD_MS;
}

void board_read_ir(int16_t ir[BOARD_N_IR])
{
    (void)memcpy(ir, readings, sizeof readings);
}

void board_read_counters(int32_t pulses[2])
{
    pulses[0] = counters[0];
    pulses[1] = counters[1];
}

void board_set_speeds(int16_t left, int16_t right)
{
    char line[HOSTLINK_EVENT_LINE];
    (void)hostlink_speeds(line, (int32_t)sizeof line, left, right);
    put(line);
}

int board_command(board_command_t *cmd)
{
    return hostlink_command(cmd);
}

void board_report(int32_t event, int32_t x, int32_t y, uint32_t heading)
{
    char line[HOSTLINK_EVENT_LINE];
    (void)hostlink_event(line, (int32_t)sizeof line, event, x, y, heading);
    put(line);
}

void board_trace(const int16_t *in, int32_t n_in, const int16_t *out, int32_t n_out)
{
    char line[HOSTLINK_LINE];
    (void)hostlink_trace(line, (int32_t)sizeof line, in, n_in, out, n_out);
    put(line);
}

void board_report_readings(const int16_t ir[BOARD_N_IR])
{
    char line[HOSTLINK_EVENT_LINE];
    (void)hostlink_readings(line, (int32_t)sizeof line, ir);
    put(line);
}

void board_report_side(int32_t length, int32_t turn, int32_t side_heading)
{
    char line[HOSTLINK_EVENT_LINE];
    (void)hostlink_side(line, (int32_t)sizeof line, length, turn, side_heading);
    put(line);
}

int board_grasp(void)
{
    char line[HOSTLINK_LINE];
    int32_t held[1];
    put("G\n");
    (void)fflush(stdout);
    if (fgets(line, sizeof line, stdin) == NULL) {
        fail("no answer to G", "");
    }
    if ((line[0] != 'g') || (hostlink_numbers(line, held, 1) != 1)) {
        fail("bad answer to G", line);
    }
    return (held[0] != 0) ? 1 : 0;
}

void board_release(void)
{
    put("R\n");
}
