# The executables' malloc (issue 13). Ipopt 3.11 builds and tears down its vector, cache and
# observer objects at every solve: with glibc's malloc a quarter of a 14-control Ipopt solve
# is malloc/free (perf: malloc, _int_malloc, _int_free, malloc_consolidate). gperftools'
# tcmalloc (Debian libtcmalloc-minimal4) takes them from per-thread caches: BM_IpoptSettings
# 1.66 -> 1.23 ms, the other benchmarks within 2% but Ceres (-9%) and IK (-6%), and the
# results unchanged (checked on the toy and robot tables; README, "Speed").
#
# Only executables get it (assistopt, assistopt_bench): a program that links the libraries
# keeps the allocator it chose. Linked by file name, so the runtime package is enough; it
# resolves malloc for the whole process because it comes before libc in the link order.
# Not with ASSISTOPT_SANITIZE: AddressSanitizer brings its own malloc.
option(ASSISTOPT_TCMALLOC "Link the executables against tcmalloc_minimal when it is found" ON)
if(ASSISTOPT_TCMALLOC AND NOT ASSISTOPT_SANITIZE)
  find_library(ASSISTOPT_TCMALLOC_LIBRARY NAMES tcmalloc_minimal libtcmalloc_minimal.so.4)
  if(ASSISTOPT_TCMALLOC_LIBRARY)
    message(STATUS "assistopt: executables use tcmalloc (${ASSISTOPT_TCMALLOC_LIBRARY})")
  else()
    message(STATUS "assistopt: tcmalloc_minimal not found (Debian libtcmalloc-minimal4): "
                   "executables use the C library's malloc")
  endif()
endif()

function(assistopt_link_fast_allocator target)
  if(ASSISTOPT_TCMALLOC AND NOT ASSISTOPT_SANITIZE AND ASSISTOPT_TCMALLOC_LIBRARY)
    target_link_libraries(${target} PRIVATE ${ASSISTOPT_TCMALLOC_LIBRARY})
  endif()
endfunction()
