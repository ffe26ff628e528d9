# fastddsgen 2.3 (-typeobject) makes every default constructor of a message
# call register<Name>Types(): a locked TypeObjectFactory lookup with string
# allocations, about 2 us per message. The loop builds several messages per
# step, so this was most of `drivebench sim`'s time. The TypeObjects are
# registered once per process instead (dds::register_type_objects(), called by
# the Participant constructor). Usage: cmake -DFILE=<Name>.cxx -P this-script
file(READ ${FILE} text)
string(REGEX REPLACE "\n[ \t]*// Just to register all known types\n[ \t]*register[A-Za-z0-9_]*Types\\(\\);" "" stripped "${text}")
string(REGEX MATCH "register[A-Za-z0-9_]*Types\\(\\);" left "${stripped}")
if(left)
  message(FATAL_ERROR "${FILE}: a constructor still calls ${left} (fastddsgen output changed?)")
endif()
file(WRITE ${FILE} "${stripped}")
