// A macro that writes a file and includes what it wrote, as strings.inc's Parse_String does.
#macro Log_Frame(Text)
  #fopen Log "frames.log" write
  #write (Log, Text, "\n")
  #fclose Log
  #include "frames.log"
#end
