"""The simulated Crazyflie's log TOC as data: one line per log variable, ``group.name  type``.

The core-module lines are the firmware's own names and types (Crazyflie firmware 2024-04 as
observed over CRTP, shared/reference/firmware-toc.md), for the groups the simulator can give a
value: a variable it cannot simulate is left out rather than logged as a made-up number (the
list and the reasons are in docs/sim.md). The platform lines (``pm``, ``radio``, ``extrx``) and
the LED-ring lines are what a Crazyflie 2.1 declares. Deck variables (``motion``, ``range``)
join the TOC in ``log`` when the deck is fitted. Pure data.
"""

from __future__ import annotations

__all__ = ["LEFT_OUT", "LOG_ROWS"]

#: Firmware log variables of the simulated groups that the simulator leaves out, and why.
LEFT_OUT = {
    "stabilizer.intToOut": "the interrupt-to-output latency of a real MCU; no such thing here",
    "kalman.rtPred": "measured task rates of the Kalman task, which the simulator does not run",
    "kalman.rtUpdate": "measured task rates of the Kalman task, which the simulator does not run",
    "kalman.rtFinal": "measured task rates of the Kalman task, which the simulator does not run",
    "pm.extCurr": "reads an expansion-port ADC pin; no deck drives it",
    "pm.extVbat": "reads an expansion-port ADC pin; no deck drives it",
    "pm.extVbatMV": "reads an expansion-port ADC pin; no deck drives it",
    "pm.temp": "the charger chip's temperature sensor is not modelled",
    **{
        f"health.{name}": "results of the propeller and battery tests, which are not simulated"
        for name in (
            "batteryPass",
            "batterySag",
            "motorPass",
            "motorTestCount",
            *(f"motorVar{axis}M{n}" for axis in "XY" for n in range(1, 5)),
        )
    },
}

LOG_ROWS = """
acc.x                            f
acc.y                            f
acc.z                            f
baro.asl                         f
baro.pressure                    f
baro.temp                        f
controller.accelz                f
controller.actuatorThrust        f
controller.cmd_pitch             f
controller.cmd_roll              f
controller.cmd_thrust            f
controller.cmd_yaw               f
controller.ctr_yaw               i16
controller.pitch                 f
controller.pitchRate             f
controller.r_pitch               f
controller.r_roll                f
controller.r_yaw                 f
controller.roll                  f
controller.rollRate              f
controller.yaw                   f
controller.yawRate               f
ctrlMel.accelz                   f
ctrlMel.cmd_pitch                f
ctrlMel.cmd_roll                 f
ctrlMel.cmd_thrust               f
ctrlMel.cmd_yaw                  f
ctrlMel.i_err_x                  f
ctrlMel.i_err_y                  f
ctrlMel.i_err_z                  f
ctrlMel.r_pitch                  f
ctrlMel.r_roll                   f
ctrlMel.r_yaw                    f
ctrlMel.zdx                      f
ctrlMel.zdy                      f
ctrlMel.zdz                      f
ctrltarget.ax                    f
ctrltarget.ay                    f
ctrltarget.az                    f
ctrltarget.pitch                 f
ctrltarget.roll                  f
ctrltarget.vx                    f
ctrltarget.vy                    f
ctrltarget.vz                    f
ctrltarget.x                     f
ctrltarget.y                     f
ctrltarget.yaw                   f
ctrltarget.z                     f
ctrltargetZ.ax                   i16
ctrltargetZ.ay                   i16
ctrltargetZ.az                   i16
ctrltargetZ.vx                   i16
ctrltargetZ.vy                   i16
ctrltargetZ.vz                   i16
ctrltargetZ.x                    i16
ctrltargetZ.y                    i16
ctrltargetZ.z                    i16
extrx.AltHold                    u8
extrx.Arm                        u8
extrx.pitch                      f
extrx.pitchRate                  f
extrx.roll                       f
extrx.rollRate                   f
extrx.thrust                     f
extrx.yawRate                    f
extrx.zVel                       f
gyro.x                           f
gyro.y                           f
gyro.z                           f
kalman.q0                        f
kalman.q1                        f
kalman.q2                        f
kalman.q3                        f
kalman.stateD0                   f
kalman.stateD1                   f
kalman.stateD2                   f
kalman.statePX                   f
kalman.statePY                   f
kalman.statePZ                   f
kalman.stateX                    f
kalman.stateY                    f
kalman.stateZ                    f
kalman.varD0                     f
kalman.varD1                     f
kalman.varD2                     f
kalman.varPX                     f
kalman.varPY                     f
kalman.varPZ                     f
kalman.varX                      f
kalman.varY                      f
kalman.varZ                      f
locSrv.qw                        f
locSrv.qx                        f
locSrv.qy                        f
locSrv.qz                        f
locSrv.x                         f
locSrv.y                         f
locSrv.z                         f
memTst.errCntW                   u32
motor.m1                         u16
motor.m1req                      i32
motor.m2                         u16
motor.m2req                      i32
motor.m3                         u16
motor.m3req                      i32
motor.m4                         u16
motor.m4req                      i32
pid_attitude.pitch_outD          f
pid_attitude.pitch_outFF         f
pid_attitude.pitch_outI          f
pid_attitude.pitch_outP          f
pid_attitude.roll_outD           f
pid_attitude.roll_outFF          f
pid_attitude.roll_outI           f
pid_attitude.roll_outP           f
pid_attitude.yaw_outD            f
pid_attitude.yaw_outFF           f
pid_attitude.yaw_outI            f
pid_attitude.yaw_outP            f
pid_rate.pitch_outD              f
pid_rate.pitch_outFF             f
pid_rate.pitch_outI              f
pid_rate.pitch_outP              f
pid_rate.roll_outD               f
pid_rate.roll_outFF              f
pid_rate.roll_outI               f
pid_rate.roll_outP               f
pid_rate.yaw_outD                f
pid_rate.yaw_outFF               f
pid_rate.yaw_outI                f
pid_rate.yaw_outP                f
pm.batteryLevel                  u8
pm.chargeCurrent                 f
pm.state                         i8
pm.vbat                          f
pm.vbatMV                        u16
posCtl.bodyVX                    f
posCtl.bodyVY                    f
posCtl.bodyX                     f
posCtl.bodyY                     f
posCtl.targetVX                  f
posCtl.targetVY                  f
posCtl.targetVZ                  f
posCtl.targetX                   f
posCtl.targetY                   f
posCtl.targetZ                   f
posCtl.VXd                       f
posCtl.VXff                      f
posCtl.VXi                       f
posCtl.VXp                       f
posCtl.VYd                       f
posCtl.VYff                      f
posCtl.VYi                       f
posCtl.VYp                       f
posCtl.VZd                       f
posCtl.VZff                      f
posCtl.VZi                       f
posCtl.VZp                       f
posCtl.Xd                        f
posCtl.Xff                       f
posCtl.Xi                        f
posCtl.Xp                        f
posCtl.Yd                        f
posCtl.Yff                       f
posCtl.Yi                        f
posCtl.Yp                        f
posCtl.Zd                        f
posCtl.Zff                       f
posCtl.Zi                        f
posCtl.Zp                        f
radio.isConnected                u8
radio.numRxBc                    u16
radio.numRxUc                    u16
radio.rssi                       u8
ring.effect                      u8
ring.solidBlue                   u8
ring.solidGreen                  u8
ring.solidRed                    u8
stabilizer.pitch                 f
stabilizer.roll                  f
stabilizer.rtStab                f
stabilizer.thrust                f
stabilizer.yaw                   f
stateEstimate.ax                 f
stateEstimate.ay                 f
stateEstimate.az                 f
stateEstimate.pitch              f
stateEstimate.qw                 f
stateEstimate.qx                 f
stateEstimate.qy                 f
stateEstimate.qz                 f
stateEstimate.roll               f
stateEstimate.vx                 f
stateEstimate.vy                 f
stateEstimate.vz                 f
stateEstimate.x                  f
stateEstimate.y                  f
stateEstimate.yaw                f
stateEstimate.z                  f
stateEstimateZ.ax                i16
stateEstimateZ.ay                i16
stateEstimateZ.az                i16
stateEstimateZ.quat              u32
stateEstimateZ.ratePitch         i16
stateEstimateZ.rateRoll          i16
stateEstimateZ.rateYaw           i16
stateEstimateZ.vx                i16
stateEstimateZ.vy                i16
stateEstimateZ.vz                i16
stateEstimateZ.x                 i16
stateEstimateZ.y                 i16
stateEstimateZ.z                 i16
supervisor.info                  u16
sys.canfly                       u8
sys.isFlying                     u8
sys.isTumbled                    u8
sys.testLogParam                 i8
"""
