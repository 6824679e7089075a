// A macro that writes a log only when it is given a file name, as the mesh_camera sample's
// macros write their mesh only when given one (`#if (c_file!="") #fopen fmesh c_file write`).
#macro Log_Frame(Name, Text)
  #if (Name != "")
    #fopen Log Name write
    #write (Log, Text, "\n")
    #fclose Log
  #end
#end
