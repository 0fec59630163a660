# Runs an on-board image under qemu-system-arm and checks its report.
#   cmake -DQEMU=... -DMACHINE=mps2-an500 -DCPU=cortex-m7 -DIMAGE=x.elf -DOUT=x.txt
#         [-DREFERENCE=onboard_plan_reference] [-DTOLERANCE=1e-6] [-DTIMEOUT=600]
#         -P RunOnboard.cmake
# -icount shift=0: one guest instruction per virtual nanosecond, deterministic,
# so the image's tick counter counts instructions. Fails when QEMU times out or
# exits non-zero, or (with REFERENCE) when the host's plan differs.
if(NOT TIMEOUT)
  set(TIMEOUT 600)
endif()
if(NOT TOLERANCE)
  set(TOLERANCE 1e-6)
endif()
execute_process(
  COMMAND ${QEMU} -M ${MACHINE} -cpu ${CPU} -nographic -monitor none -serial none
          -icount shift=0 -semihosting-config enable=on,target=native -kernel ${IMAGE}
  OUTPUT_FILE ${OUT} ERROR_FILE ${OUT} RESULT_VARIABLE rc TIMEOUT ${TIMEOUT})
file(READ ${OUT} report)
message("${report}")
if(NOT rc STREQUAL "0")
  message(FATAL_ERROR "${IMAGE} under ${QEMU} -M ${MACHINE}: exit status or error: ${rc}")
endif()
if(REFERENCE)
  execute_process(COMMAND ${REFERENCE} --compare ${OUT} --tolerance ${TOLERANCE} RESULT_VARIABLE rc)
  if(NOT rc STREQUAL "0")
    message(FATAL_ERROR "the target's plan differs from the host's (see above)")
  endif()
endif()
