/* NOT K-TEAM'S HEADER.  Minimal declarations of the Khepera BIOS calls that
 * board_khepera.c uses, so that it compiles here (-mcpu=cpu32, strict C99).
 * Build for the robot against K-Team's own <sys/kos.h> (the Khepera cross
 * tools), never against this file: the IRSENSOR layout below is a guess.
 *
 * Reconstructed from public Khepera programs that include <sys/kos.h> (found
 * with the code search; cited in board_khepera.c).  Only the names and the
 * argument counts are confirmed by those programs; the integer widths follow
 * their use (int32/uint32 variables).
 */
#ifndef FUZZYC_KOS_DECLARATIONS_H
#define FUZZYC_KOS_DECLARATIONS_H

typedef signed char int8;
typedef unsigned char uint8;
typedef short int16;
typedef unsigned short uint16;
typedef long int32;
typedef unsigned long uint32;

/* Managers, reset at the start of main (K-Team's template program). */
void com_reset(void);
void var_reset(void);
void sens_reset(void);
void str_reset(void);
void mot_reset(void);

/* Tasks and time. */
int32 install_task(char *name, uint32 stack, void (*task)(void));
void tim_suspend_task(uint32 ms);
uint32 tim_get_ticcount(void);

/* Motors: speeds in pulses per 10 ms (1 unit = 8 mm/s), positions in pulses. */
int32 mot_new_speed_2m(int32 first, int32 second);
int32 mot_put_sensors_2m(int32 left, int32 right);
int32 mot_get_position(int32 motor);

/* IR sensors: the BIOS's sensor process publishes the latest readings. */
typedef struct {
    uint32 oProximitySensor[8];     /* field name confirmed; layout and width NOT */
} IRSENSOR;
IRSENSOR *sens_get_pointer(void);

/* Serial line (the NRS Khepera II program's comm.c): ser_receive_byte gives -1 when no byte waits.
   The return type of ser_send_buffer is NOT confirmed (the board casts its result to void). */
void ser_reset(void);
int32 ser_receive_byte(void);
int32 ser_send_buffer(uint8 *buffer, uint32 count);

#endif
