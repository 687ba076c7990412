"""cflib's warm boot into the bootloader and back, and a refused flash write."""

import sys
import time

import cflib.crtp
from cflib.bootloader import Bootloader
from cflib.bootloader.boottypes import BootVersion, TargetTypes
from cflib.crazyflie import Crazyflie
from cflib.crazyflie.syncCrazyflie import SyncCrazyflie

uri = sys.argv[1]
cflib.crtp.init_drivers()
bootloader = Bootloader(uri)
started = bootloader.start_bootloader(warm_boot=True)
print("STARTED", started, BootVersion.is_cf2(bootloader.protocol_version))
nrf = bootloader.get_target(TargetTypes.NRF51)
stm = bootloader.get_target(TargetTypes.STM32)
print("TARGETS", nrf.page_size, nrf.flash_pages, stm.page_size, stm.flash_pages)
loader = bootloader._cload  # the protocol object cflib's flash() drives
written = loader.write_flash(TargetTypes.STM32, 0, stm.start_page, 1)
print("FLASH", written, loader.error_code)
print("FIRMWARE", bootloader.reset_to_firmware())
bootloader.close()
time.sleep(1.0)
with SyncCrazyflie(uri, cf=Crazyflie(rw_cache=None)) as scf:
    print("BACK", scf.cf.param.get_value("pid_rate.roll_kp"))
