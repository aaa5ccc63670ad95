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
 * robot's serial handler would.  A malformed or unknown line stops the program
 * with exit code 3 and a message on stderr, which the host reports.
 */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "board.h"

#define QUEUE 4
#define LINE 640

static int16_t readings[BOARD_N_IR];
static int32_t counters[2];
static uint32_t periods;
static board_command_t queue[QUEUE];
static int queued;

static void fail(const char *what, const char *line)
{
    (void)fprintf(stderr, "sil board: %s: %s\n", what, line);
    exit(3);
}

/* The integers of line after its letter: how many were read (at most max). */
static int numbers(const char *line, int32_t *out, int max)
{
    const char *p = &line[1];
    int n = 0;
    for (;;) {
        char *end;
        long v;
        while (*p == ' ') {
            ++p;
        }
        if ((*p == '\n') || (*p == '\0')) {
            return n;
        }
        v = strtol(p, &end, 10);
        if ((end == p) || (n == max)) {
            fail("bad line", line);
        }
        out[n] = (int32_t)v;
        ++n;
        p = end;
    }
}

static void enqueue(int32_t kind, const char *line, int expected)
{
    board_command_t *c;
    int n;
    if (queued == QUEUE) {
        fail("too many commands in one period", line);
    }
    c = &queue[queued];
    c->kind = kind;
    n = numbers(line, c->value, (2 * BOARD_MAX_POINTS) + 1);
    if (kind == BOARD_CMD_PATH) {
        if ((n < 1) || (c->value[0] < 1) || (c->value[0] > BOARD_MAX_POINTS) || (n != (1 + (2 * c->value[0])))) {
            fail("bad path", line);
        }
        c->count = c->value[0];
        (void)memmove(c->value, &c->value[1], sizeof(int32_t) * 2u * (size_t)c->count);
    } else if (n != expected) {
        fail("wrong number of values", line);
    } else {
        /* a command of fixed length */
    }
    ++queued;
}

int main(void)
{
    program_run();
    return 0;
}

void board_init(void)
{
    periods = 0;
    queued = 0;
}

int board_wait_period(void)
{
    char line[LINE];
    (void)fflush(stdout);
    while (fgets(line, sizeof line, stdin) != NULL) {
        int32_t v[BOARD_N_IR + 2];
        int k;
        switch (line[0]) {
        case 'S':
            if (numbers(line, v, BOARD_N_IR + 2) != (BOARD_N_IR + 2)) {
                fail("wrong number of values", line);
            }
            for (k = 0; k < BOARD_N_IR; ++k) {
                readings[k] = (int16_t)((v[k] < 0) ? 0 : ((v[k] > 1023) ? 1023 : v[k]));
            }
            counters[0] = v[BOARD_N_IR];
            counters[1] = v[BOARD_N_IR + 1];
            ++periods;
            return 1;
        case 'P': enqueue(BOARD_CMD_POSE, line, 3); break;
        case 'C': enqueue(BOARD_CMD_CONFIG, line, 4); break;
        case 'W': enqueue(BOARD_CMD_PATH, line, 0); break;
        case 'M': enqueue(BOARD_CMD_MODE, line, 1); break;
        case 'D': enqueue(BOARD_CMD_DROP, line, 2); break;
        case 'X': enqueue(BOARD_CMD_EXPLORE, line, 20); break;
        case 'Q': return 0;
        default: fail("unknown line", line);
        }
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
    (void)printf("V %d %d\n", (int)left, (int)right);
}

int board_command(board_command_t *cmd)
{
    if (queued == 0) {
        return 0;
    }
    *cmd = queue[0];
    --queued;
    (void)memmove(queue, &queue[1], sizeof(board_command_t) * (size_t)queued);
    return 1;
}

void board_report(int32_t event, int32_t x, int32_t y, uint32_t heading)
{
    (void)printf("E %ld %ld %ld %lu\n", (long)event, (long)x, (long)y, (unsigned long)heading);
}

void board_trace(const int16_t *in, int32_t n_in, const int16_t *out, int32_t n_out)
{
    int32_t k;
    (void)printf("O %ld", (long)n_in);
    for (k = 0; k < n_in; ++k) {
        (void)printf(" %d", (int)in[k]);
    }
    (void)printf(" %ld", (long)n_out);
    for (k = 0; k < n_out; ++k) {
        (void)printf(" %d", (int)out[k]);
    }
    (void)printf("\n");
}

void board_report_readings(const int16_t ir[BOARD_N_IR])
{
    int k;
    (void)printf("I");
    for (k = 0; k < BOARD_N_IR; ++k) {
        (void)printf(" %d", (int)ir[k]);
    }
    (void)printf("\n");
}

void board_report_side(int32_t length, int32_t turn, int32_t side_heading)
{
    (void)printf("E %d %ld %ld %ld\n", BOARD_EVENT_SIDE, (long)length, (long)turn, (long)side_heading);
}

int board_grasp(void)
{
    char line[LINE];
    int32_t held[1];
    (void)printf("G\n");
    (void)fflush(stdout);
    if (fgets(line, sizeof line, stdin) == NULL) {
        fail("no answer to G", "");
    }
    if ((line[0] != 'g') || (numbers(line, held, 1) != 1)) {
        fail("bad answer to G", line);
    }
    return (held[0] != 0) ? 1 : 0;
}

void board_release(void)
{
    (void)printf("R\n");
}
