"""The simulated Crazyflie's parameter TOC as data: one line per parameter, as the firmware has it.

Each line is ``group.name  type  access [P] [C]  default``: the TOC type (``u8`` … ``f``), RO or
RW, P for persistent (extended type 1), C for the core flag, and the value read back after
boot. The core-module lines are the firmware's own (Crazyflie firmware 2024-04 as observed over
CRTP, shared/reference/firmware-toc.md); the platform lines (``cpu``, ``pm``, ``health``,
``led``, ``powerDist``, ``imu_sensors``), the deck lines (``deck``, ``ring``) and the two
mainline-2026 ``supervisor`` lines are what a Crazyflie 2.1 of mainline 2026 declares. What the
simulator changes about them (vehicle-model defaults, build options, the fitted decks) lives in
``param_table``. Pure data.
"""

from __future__ import annotations

__all__ = ["DIFFERENT", "PARAM_ROWS"]

#: Firmware parameters the simulator answers with another default than the reference build.
DIFFERENT = {
    "stabilizer.estimator": (
        "reads back the active estimator: 1 (complementary) without a positioning deck, 2 "
        "(Kalman) with the Flow deck; the reference build forced Kalman"
    ),
    "ctrlMel.mass": (
        "the simulated platform's CF_MASS, 0.029 kg as in mainline 2026 (the reference build "
        "had 0.027 kg)"
    ),
}

PARAM_ROWS = """
commander.enHighLevel            u8   RW C     0
cpu.flash                        u16  RO C     1024
cpu.id0                          u32  RO C     4325443
cpu.id1                          u32  RO C     1297289780
cpu.id2                          u32  RO C     0
crtpsrv.echoDelay                u16  RW       0
ctrlMel.i_range_m_xy             f    RW P     1.0
ctrlMel.i_range_m_z              f    RW P     1500.0
ctrlMel.i_range_xy               f    RW P     2.0
ctrlMel.i_range_z                f    RW P     0.4
ctrlMel.kd_omega_rp              f    RW P C   200.0
ctrlMel.kd_xy                    f    RW P C   0.2
ctrlMel.kd_z                     f    RW P C   0.4
ctrlMel.ki_m_xy                  f    RW P C   0.0
ctrlMel.ki_m_z                   f    RW P C   500.0
ctrlMel.ki_xy                    f    RW P C   0.05
ctrlMel.ki_z                     f    RW P C   0.05
ctrlMel.kp_xy                    f    RW P C   0.4
ctrlMel.kp_z                     f    RW P C   1.25
ctrlMel.kR_xy                    f    RW P C   70000.0
ctrlMel.kR_z                     f    RW P C   60000.0
ctrlMel.kw_xy                    f    RW P C   20000.0
ctrlMel.kw_z                     f    RW P C   12000.0
ctrlMel.mass                     f    RW P C   0.027
ctrlMel.massThrust               f    RW P C   132000.0
deck.bcActiveMarker              u8   RO C     0
deck.bcAI                        u8   RO C     0
deck.bcBuzzer                    u8   RO C     0
deck.bcCPPM                      u8   RO       0
deck.bcDWM1000                   u8   RO C     0
deck.bcFlapperDeck               u8   RO C     0
deck.bcFlow                      u8   RO C     0
deck.bcFlow2                     u8   RO C     0
deck.bcGTGPS                     u8   RO       0
deck.bcLedRing                   u8   RO C     0
deck.bcLhTester                  u8   RO       0
deck.bcLighthouse4               u8   RO C     0
deck.bcLoco                      u8   RO C     0
deck.bcMultiranger               u8   RO C     0
deck.bcOA                        u8   RO       0
deck.bcUSD                       u8   RO C     0
deck.bcZRanger                   u8   RO C     0
deck.bcZRanger2                  u8   RO C     0
firmware.modified                u8   RO C     1
firmware.revision0               u32  RO C     1783442688
firmware.revision1               u16  RO C     27555
flightmode.althold               u8   RW C     0
flightmode.poshold               u8   RW C     0
flightmode.posSet                u8   RW C     0
flightmode.stabModePitch         u8   RW C     1
flightmode.stabModeRoll          u8   RW C     1
flightmode.stabModeYaw           u8   RW C     0
flightmode.yawMode               u8   RW       2
health.batTestPWMRatio           u16  RW P C   40000
health.propTestPWMRatio          u16  RW P C   0
health.startBatTest              u8   RW C     0
health.startPropTest             u8   RW C     0
hlCommander.groupmask            u8   RW C     0
hlCommander.vland                f    RW C     0.5
hlCommander.vtoff                f    RW C     0.5
imu_sensors.AK8963               u8   RO       0
imu_sensors.BMM150               u8   RO       0
imu_sensors.BMP285               u8   RO       0
imu_sensors.BMP3XX               u8   RO       1
imu_sensors.BoschAccSel          u8   RW       0
imu_sensors.BoschGyrSel          u8   RW       0
imu_sensors.imuPhi               f    RW P     0.0
imu_sensors.imuPsi               f    RW P     0.0
imu_sensors.imuTheta             f    RW P     0.0
imu_sensors.LPS25H               u8   RO       0
kalman.initialX                  f    RW C     0.0
kalman.initialY                  f    RW C     0.0
kalman.initialYaw                f    RW C     0.0
kalman.initialZ                  f    RW C     0.0
kalman.maxPos                    f    RW C     100.0
kalman.maxVel                    f    RW C     10.0
kalman.mNBaro                    f    RW P C   2.0
kalman.mNGyro_rollpitch          f    RW P C   0.1
kalman.mNGyro_yaw                f    RW P C   0.1
kalman.pNAcc_xy                  f    RW P C   0.5
kalman.pNAcc_z                   f    RW P C   1.0
kalman.pNAtt                     f    RW P C   0.0
kalman.pNPos                     f    RW P C   0.0
kalman.pNVel                     f    RW P C   0.0
kalman.resetEstimation           u8   RW C     0
kalman.robustTdoa                u8   RW C     0
kalman.robustTwr                 u8   RW C     0
led.bitmask                      u8   RW       0
locSrv.enLhAngleStream           u8   RW C     0
locSrv.enRangeStreamFP32         u8   RW C     0
locSrv.extPosStdDev              f    RW C     0.01
locSrv.extQuatStdDev             f    RW C     0.0045
memTst.resetW                    u8   RW       0
pid_attitude.attFiltCut          f    RW P     15.0
pid_attitude.attFiltEn           i8   RW P     0
pid_attitude.pitch_kd            f    RW P     0.0
pid_attitude.pitch_kff           f    RW P     0.0
pid_attitude.pitch_ki            f    RW P     3.0
pid_attitude.pitch_kp            f    RW P     6.0
pid_attitude.roll_kd             f    RW P     0.0
pid_attitude.roll_kff            f    RW P     0.0
pid_attitude.roll_ki             f    RW P     3.0
pid_attitude.roll_kp             f    RW P     6.0
pid_attitude.yaw_kd              f    RW P     0.35
pid_attitude.yaw_kff             f    RW P     0.0
pid_attitude.yaw_ki              f    RW P     1.0
pid_attitude.yaw_kp              f    RW P     6.0
pid_attitude.yawMaxDelta         f    RW P     0.0
pid_rate.omxFiltCut              f    RW P     30.0
pid_rate.omyFiltCut              f    RW P     30.0
pid_rate.omzFiltCut              f    RW P     30.0
pid_rate.pitch_kd                f    RW P     2.5
pid_rate.pitch_kff               f    RW P     0.0
pid_rate.pitch_ki                f    RW P     500.0
pid_rate.pitch_kp                f    RW P     250.0
pid_rate.rateFiltEn              i8   RW P     0
pid_rate.roll_kd                 f    RW P     2.5
pid_rate.roll_kff                f    RW P     0.0
pid_rate.roll_ki                 f    RW P     500.0
pid_rate.roll_kp                 f    RW P     250.0
pid_rate.yaw_kd                  f    RW P     0.0
pid_rate.yaw_kff                 f    RW P     0.0
pid_rate.yaw_ki                  f    RW P     16.7
pid_rate.yaw_kp                  f    RW P     120.0
pm.criticalLowVoltage            f    RW P C   3.0
pm.lowVoltage                    f    RW P C   3.2
posCtlPid.pLimit                 f    RW P     20.0
posCtlPid.rLimit                 f    RW P     20.0
posCtlPid.thrustBase             u16  RW P     36000
posCtlPid.thrustMin              u16  RW P     20000
posCtlPid.xKd                    f    RW P     0.0
posCtlPid.xKff                   f    RW P     0.0
posCtlPid.xKi                    f    RW P     0.0
posCtlPid.xKp                    f    RW P     2.0
posCtlPid.xVelMax                f    RW P     1.0
posCtlPid.yKd                    f    RW P     0.0
posCtlPid.yKff                   f    RW P     0.0
posCtlPid.yKi                    f    RW P     0.0
posCtlPid.yKp                    f    RW P     2.0
posCtlPid.yVelMax                f    RW P     1.0
posCtlPid.zKd                    f    RW P     0.0
posCtlPid.zKff                   f    RW P     0.0
posCtlPid.zKi                    f    RW P     0.5
posCtlPid.zKp                    f    RW P     2.0
posCtlPid.zVelMax                f    RW P     1.0
posEstAlt.estAlphaAsl             f    RW P C   0.9
posEstAlt.estAlphaZr              f    RW P C   0.9
posEstAlt.vAccDeadband            f    RW P C   0.04
posEstAlt.velFactor               f    RW P     1.0
posEstAlt.velZAlpha               f    RW P     0.995
powerDist.idleThrust             u32  RW P C   0
ring.effect                      u8   RW P C   6
ring.emptyCharge                 f    RW C     3.1
ring.fadeColor                   u32  RW C     0
ring.fadeTime                    f    RW C     0.5
ring.fullCharge                  f    RW C     4.2
ring.glowstep                    f    RW       0.05
ring.headlightEnable             u8   RW       0
ring.neffect                     u32  RO C     19
ring.solidBlue                   u8   RW       20
ring.solidGreen                  u8   RW       20
ring.solidRed                    u8   RW       20
stabilizer.controller            u8   RW C     1
stabilizer.estimator             u8   RW C     2
stabilizer.stop                  u8   RW C     0
supervisor.infdmp                u8   RW       0
supervisor.landedTimeout         u16  RW P     3000
supervisor.prefltTimeout         u16  RW P     30000
supervisor.tmblChckEn            u8   RW P     1
system.arm                       i8   RW C     0
system.assertInfo                u8   RW       0
system.doAssert                  u8   RW       0
system.selftestPassed            i8   RO C     1
system.storageReformat           u8   RW       0
system.storageStats              u8   RW       0
system.taskDump                  u8   RW C     0
system.testLogParam              u8   RW       0
velCtlPid.vxKd                   f    RW P     0.0
velCtlPid.vxKFF                  f    RW P     0.0
velCtlPid.vxKi                   f    RW P     1.0
velCtlPid.vxKp                   f    RW P     25.0
velCtlPid.vyKd                   f    RW P     0.0
velCtlPid.vyKFF                  f    RW P     0.0
velCtlPid.vyKi                   f    RW P     1.0
velCtlPid.vyKp                   f    RW P     25.0
velCtlPid.vzKd                   f    RW P     0.0
velCtlPid.vzKFF                  f    RW P     0.0
velCtlPid.vzKi                   f    RW P     15.0
velCtlPid.vzKp                   f    RW P     25.0
"""
