<?xml version="1.0" encoding="UTF-8"?>
<!-- Template: CMake fills in the source list. No FMI3_FUNCTION_PREFIX is defined, so the
     binary exports the plain fmi3 names (fmi3DoStep, ...). -->
<fmiBuildDescription fmiVersion="3.0">
  <BuildConfiguration modelIdentifier="Scheduler" description="Shared library for any platform">
    <SourceFileSet language="C99">
@BUILD_SOURCE_FILES@
    </SourceFileSet>
  </BuildConfiguration>
</fmiBuildDescription>
