/* A test double of the Khepera BIOS, to run board_khepera.c's host link off the robot.
 *
 * Linked with board_khepera.c, hostlink.c and the program below (its main is
 * the board's): install_task runs the task at once; the serial line delivers
 * $KHEPERA_STUB_JUNK at once (what the S-loader leaves), then standard input
 * (a pipe, or a pty for `fuzzyc tether`) at most 48 bytes per control period
 * (9600 baud over 50 ms), and what the board sends goes to standard output.
 * A period lasts a tenth of its time.  The program writes each command it is
 * given, and the motor speeds, to standard error.
 */
#define _POSIX_C_SOURCE 200809L

#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

#include <sys/kos.h>

#include "board.h"

#define BYTES_PER_PERIOD 48

static const char *junk;
static long given;          /* bytes of standard input given in this period */
static uint32 ticks;
static IRSENSOR sensors;

void com_reset(void) {}
void var_reset(void) {}
void sens_reset(void) {}
void str_reset(void) {}
void mot_reset(void) {}

void ser_reset(void)
{
    junk = getenv("KHEPERA_STUB_JUNK");
    junk = (junk == NULL) ? "" : junk;
}

int32 install_task(char *name, uint32 stack, void (*task)(void))
{
    (void)name;
    (void)stack;
    task();
    return 0;
}

void tim_suspend_task(uint32 ms)
{
    struct timespec pause;
    pause.tv_sec = 0;
    pause.tv_nsec = (long)ms * 100000L;
    (void)nanosleep(&pause, NULL);
    ticks += ms;
    given = 0;
}

uint32 tim_get_ticcount(void)
{
    return ticks;
}

int32 mot_new_speed_2m(int32 first, int32 second)
{
    (void)fprintf(stderr, "speeds %ld %ld\n", (long)first, (long)second);
    return 0;
}

int32 mot_put_sensors_2m(int32 left, int32 right)
{
    (void)left;
    (void)right;
    return 0;
}

int32 mot_get_position(int32 motor)
{
    return motor;
}

IRSENSOR *sens_get_pointer(void)
{
    return &sensors;
}

int32 ser_receive_byte(void)
{
    unsigned char c;
    if (*junk != '\0') {
        return (int32)(unsigned char)*junk++;
    }
    if ((ticks == 0u) || (given == BYTES_PER_PERIOD)) {
        return -1;      /* nothing more arrives before the next period */
    }
    if (read(0, &c, 1) != 1) {
        return -1;      /* the end of a pipe, or nothing waiting on a non-blocking pty */
    }
    ++given;
    return (int32)c;
}

int32 ser_send_buffer(uint8 *buffer, uint32 count)
{
    (void)fwrite(buffer, 1, count, stdout);
    (void)fflush(stdout);
    return 0;
}

/* The program: each command as "cmd KIND COUNT VALUES..."; a mode answered with a Replan and a
   side, the first path with a Replan (and readings) at the start pose, the second with the goal, the
   exploration settings with a side of 66.8 mm and the task done. */
void program_run(void)
{
    static const int values[] = { 0, 3, 0, 4, 1, 2, 20 };      /* by enum board_command_kind */
    board_command_t c;
    board_command_t pose = { BOARD_CMD_POSE, 0, { 0 } };
    int periods = 0;
    int paths = 0;
    board_init();
    while ((board_wait_period() != 0) && (periods < 1000)) {
        ++periods;
        while (board_command(&c) != 0) {
            int n = (c.kind == BOARD_CMD_PATH) ? (2 * (int)c.count) : values[c.kind];
            int k;
            (void)fprintf(stderr, "cmd %ld %ld", (long)c.kind, (long)c.count);
            for (k = 0; k < n; ++k) {
                (void)fprintf(stderr, " %ld", (long)c.value[k]);
            }
            (void)fprintf(stderr, "\n");
            if (c.kind == BOARD_CMD_MODE) {
                board_report(BOARD_EVENT_REPLAN, c.value[0], -c.value[0], 4000000000u);
                board_report_side(-7, 8, -9);
            } else if (c.kind == BOARD_CMD_POSE) {
                pose = c;
            } else if (c.kind == BOARD_CMD_PATH) {
                static const int16_t seen[BOARD_N_IR] = { 0, 12, 300, 900, 1023, 40, 0, 7 };
                ++paths;
                board_report((paths == 1) ? BOARD_EVENT_REPLAN : BOARD_EVENT_GOAL, pose.value[0], pose.value[1],
                             (uint32_t)pose.value[2]);
                if (paths == 1) {
                    board_report_readings(seen);
                }
            } else if (c.kind == BOARD_CMD_EXPLORE) {
                board_report_side(668, 1, 2);
                board_report(BOARD_EVENT_DONE, pose.value[0], pose.value[1], (uint32_t)pose.value[2]);
            } else {
                /* settings, drops: written only */
            }
        }
    }
    (void)fprintf(stderr, "stopped after %d periods\n", periods);
}
