/* QEMU mps2-an386 (ARM MPS2 + AN386, Cortex-M4F): 4 MiB ZBT SSRAM1 at 0x0 holds code and the
   vector table, 4 MiB SSRAM2/3 at 0x2000_0000 is data. For a real board put its flash and RAM
   here (STM32F407: FLASH 0x0800_0000 1024K, RAM 0x2000_0000 128K). */
MEMORY
{
  FLASH : ORIGIN = 0x00000000, LENGTH = 4M
  RAM   : ORIGIN = 0x20000000, LENGTH = 4M
}
