/* The Khepera board: board.h over the K-Team Khepera BIOS (<sys/kos.h>).
 *
 * It cannot run here; it compiles warning-free for -mcpu=cpu32 against the
 * BIOS declarations (firmware/bios/sys/kos.h stands in for K-Team's header).
 * Where each call comes from (public programs found with the code search;
 * K-Team's BIOS manual itself was not in the searchable corpora):
 *
 *  - com_reset, var_reset, sens_reset, str_reset, mot_reset at the start of
 *    main, then install_task(name, stack, function): K-Team's template program
 *    ("Template File", K-TEAM Project Management) as used in a public Khepera
 *    neural-network program.  Confirmed: names, argument count, order.
 *  - sens_get_pointer() -> IRSENSOR *, readings in ->oProximitySensor[i]: the
 *    same program (it publishes the pointer with tim_define_association
 *    "IR sens").  Confirmed: names.  NOT confirmed: the field's width and the
 *    structure's layout (use K-Team's header), and the 0 .. 1023 range (that
 *    program's comment says "1020 seems to be max").
 *  - mot_new_speed_2m(a, b), speeds in Khepera units (8 mm/s, pulses per
 *    10 ms): used by several public programs.  NOT confirmed: the argument
 *    ORDER.  Two public programs pass the right wheel first
 *    (mot_new_speed_2m(v_right_wheel, v_left_wheel), and a "RIGHT, LEFT"
 *    comment), while the serial protocol's D command takes left, right.  This
 *    board passes left, right; define KHEPERA_RIGHT_FIRST to swap, and check
 *    on the robot with a slow turn before anything else.
 *  - mot_get_position(motor), motor 0 = left, 1 = right, in pulses (12 per mm),
 *    and mot_put_sensors_2m(0, 0) to zero both counters: a public Khepera II
 *    program (NRS odometer node).  Confirmed: names and arguments.  NOT
 *    confirmed: that 0 is the left motor.
 *  - tim_suspend_task(ms): public Khepera and Koala programs ("pauses for
 *    2 ms").  Confirmed: milliseconds.
 *  - tim_get_ticcount(): a public Khepera program that times its cycles with
 *    it.  NOT confirmed: the unit (that program treats it as milliseconds;
 *    this board does too).
 *
 * NOT WRITTEN YET: the link to the host.  Commands and events (subgoals,
 * Replan, drop) would travel over the serial line or the radio turret with the
 * SIL board's line protocol; here board_command reports nothing and
 * board_report drops the event, so a program that waits for its path from the
 * host stands still.
 */
#include <sys/kos.h>

#include "board.h"

static IRSENSOR *sensors;
static uint32 start;
static uint32 next;

void board_init(void)
{
    sensors = sens_get_pointer();
    (void)mot_put_sensors_2m(0, 0);
    start = tim_get_ticcount();
    next = start;
}

int board_wait_period(void)
{
    uint32 now = tim_get_ticcount();
    next += BOARD_PERIOD_MS;
    if ((int32)(next - now) > 0) {
        tim_suspend_task(next - now);
    } else {
        next = now;     /* overran: start the next period now, without catching up */
    }
    return 1;
}

uint32_t board_ticks(void)
{
    return (uint32_t)(tim_get_ticcount() - start);
}

void board_read_ir(int16_t ir[BOARD_N_IR])
{
    int k;
    for (k = 0; k < BOARD_N_IR; ++k) {
        uint32 r = sensors->oProximitySensor[k];
        ir[k] = (int16_t)((r > 1023u) ? 1023u : r);
    }
}

void board_read_counters(int32_t pulses[2])
{
    pulses[0] = (int32_t)mot_get_position(0);
    pulses[1] = (int32_t)mot_get_position(1);
}

/* 1/100 units -> whole units, rounded half away from zero. */
static int32 units(int16_t centi)
{
    return centi < 0 ? -(int32)((-centi + 50) / 100) : (int32)((centi + 50) / 100);
}

void board_set_speeds(int16_t left, int16_t right)
{
#ifdef KHEPERA_RIGHT_FIRST
    (void)mot_new_speed_2m(units(right), units(left));
#else
    (void)mot_new_speed_2m(units(left), units(right));
#endif
}

int board_command(board_command_t *cmd)
{
    cmd->kind = BOARD_CMD_NONE;
    return 0;
}

void board_report(int32_t event, int32_t x, int32_t y, uint32_t heading)
{
    (void)event;
    (void)x;
    (void)y;
    (void)heading;
}

void board_report_readings(const int16_t ir[BOARD_N_IR])
{
    (void)ir;
}

void board_report_side(int32_t length, int32_t turn, int32_t side_heading)
{
    (void)length;
    (void)turn;
    (void)side_heading;
}

/* The gripper turret: NOT driven from this board; board_grasp answers "not
 * held" (the program then leaves the object: tasks.py's grasp_failed) and
 * board_release does nothing.  Why, precisely:
 *  - Confirmed: what the turret has (K-Team, "Khepera Gripper User Manual"
 *    v2.1, 16 March 1999, contents page on manualzz.com: arm, gripper,
 *    resistivity sensor, object presence sensor) and how a PC drives it over
 *    the robot's serial line: T,1,E,<arm position>, T,1,D,<0 open | 1 closed>,
 *    T,1,G (optical barrier), T,1,F (resistivity), T,1,H,0|1 (cedar's
 *    GripperSerial.cpp and a second public KheperaInterface.cpp agree;
 *    fuzzyc/khepera/protocol.py).  fuzzyc drive uses those.
 *  - Those T commands are served by the BIOS's serial command mode to a host;
 *    an onboard program cannot send them to itself, and no BIOS call that
 *    forwards such a command to a turret was found.
 *  - The one BIOS call for a turret found in a public onboard program is
 *    var_put_extension(address, value), a byte written to the extension bus
 *    (ears_khepera2.c, Richard Reeve's Khepera II code, 2005, writes a sound
 *    turret's data and load registers at addresses 48 and 52).  The gripper
 *    turret's own bus addresses and register protocol are not in any public
 *    source read here, so writing them would be a guess that moves an arm.
 * With K-Team's gripper documentation for the bus (or a BIOS turret call),
 * board_grasp is: arm down, close, read the barrier, arm up; board_release:
 * arm down, open, arm up (khepera/gripper.py does that from the PC). */
int board_grasp(void)
{
    return 0;
}

void board_release(void)
{
}

void board_trace(const int16_t *in, int32_t n_in, const int16_t *out, int32_t n_out)
{
    (void)in;
    (void)n_in;
    (void)out;
    (void)n_out;
}

static char task_name[] = "fuzzyc robot program\r\n";

int main(void)
{
    com_reset();
    var_reset();
    sens_reset();
    str_reset();
    mot_reset();
    if (install_task(task_name, 800, program_run) == -1) {
        return 1;
    }
    return 0;
}
