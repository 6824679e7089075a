//! POV-Ray 3.7.0.10's option tables: every INI keyword and every `+X`/`-X` switch, with the
//! attribute it sets and how its value is read. Written from the 3.7 source
//! (`source/frontend/processrenderoptions.cpp`) and checked against the Debian binary: a switch
//! is found by walking this table in order and taking the first entry whose command is a
//! case-insensitive prefix of the switch and whose need for a parameter matches, so the order
//! matters (`A0` before `A`, `KFF` before `KF`).

/// How an option's value is read.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Kind {
    /// `sscanf("%d")`.
    Int,
    /// `sscanf("%lf")`, stored as a 32-bit float.
    Float,
    /// On/True/Yes/1 (compared as prefixes, so an empty value is true).
    Bool,
    /// A string (file name).
    Str,
    /// A value with its own reader (file type, library path, declare, ...).
    Special,
    /// Accepted by 3.7 with a "no longer used" message, and ignored.
    Deprecated,
    /// A switch without a parameter.
    Null,
}

pub(crate) struct IniKey {
    pub keyword: &'static str,
    /// The attribute set; aliases share one (`Bits_Per_Colour` sets `Bits_Per_Color`).
    pub attr: &'static str,
    pub kind: Kind,
}

const fn k(keyword: &'static str, kind: Kind) -> IniKey {
    IniKey {
        keyword,
        attr: keyword,
        kind,
    }
}

use Kind::*;

pub(crate) const INI_KEYS: &[IniKey] = &[
    k("All_Console", Bool),
    k("All_File", Str),
    k("Antialias_Depth", Int),
    k("Antialias", Bool),
    k("Antialias_Threshold", Float),
    k("Antialias_Gamma", Float),
    k("Append_File", Bool),
    k("Bits_Per_Color", Int),
    IniKey {
        keyword: "Bits_Per_Colour",
        attr: "Bits_Per_Color",
        kind: Int,
    },
    k("Bounding", Bool),
    k("Bounding_Method", Int),
    k("Bounding_Threshold", Int),
    k("BSP_BaseAccessCost", Float),
    k("BSP_ChildAccessCost", Float),
    k("BSP_ISectCost", Float),
    k("BSP_MaxDepth", Int),
    k("BSP_MissChance", Float),
    k("Buffer_Output", Deprecated),
    k("Buffer_Size", Deprecated),
    k("Clock", Float),
    k("Clockless_Animation", Bool),
    k("Compression", Int),
    k("Continue_Trace", Bool),
    k("Create_Histogram", Deprecated),
    k("Create_Ini", Str),
    k("Cyclic_Animation", Bool),
    k("Debug_Console", Bool),
    k("Debug_File", Str),
    k("Declare", Special),
    k("Display", Bool),
    k("Display_Gamma", Special),
    k("Dither", Bool),
    k("Dither_Method", Special),
    k("Draw_Vistas", Bool),
    k("End_Column", Float),
    k("End_Row", Float),
    k("Fatal_Console", Bool),
    k("Fatal_Error_Command", Special),
    k("Fatal_Error_Return", Special),
    k("Fatal_File", Str),
    k("Field_Render", Bool),
    k("File_Gamma", Special),
    k("Final_Clock", Float),
    k("Final_Frame", Int),
    k("Frame_Step", Int),
    k("Grayscale_Output", Bool),
    k("Height", Int),
    k("High_Reproducibility", Bool),
    k("Histogram_Name", Deprecated),
    k("Histogram_Grid_Size", Deprecated),
    k("Histogram_Type", Deprecated),
    k("Initial_Clock", Float),
    k("Initial_Frame", Int),
    k("Input_File_Name", Str),
    k("Include_Header", Str),
    k("Include_Ini", Special),
    k("Jitter_Amount", Float),
    k("Jitter", Bool),
    k("Library_Path", Special),
    k("Light_Buffer", Bool),
    k("Max_Image_Buffer_Memory", Int),
    k("Odd_Field", Bool),
    k("Output_Alpha", Bool),
    k("Output_File_Name", Str),
    k("Output_File_Type", Special),
    k("Output_To_File", Bool),
    k("Palette", Special),
    k("Pause_When_Done", Bool),
    k("Post_Frame_Command", Special),
    k("Post_Frame_Return", Special),
    k("Post_Scene_Command", Special),
    k("Post_Scene_Return", Special),
    k("Preview_End_Size", Int),
    k("Preview_Start_Size", Int),
    k("Pre_Frame_Command", Special),
    k("Pre_Frame_Return", Special),
    k("Pre_Scene_Command", Special),
    k("Pre_Scene_Return", Special),
    k("Quality", Int),
    k("Radiosity_File_Name", Str),
    k("Radiosity_From_File", Bool),
    k("Radiosity_To_File", Bool),
    k("Radiosity_Vain_Pretrace", Bool),
    k("Real_Time_Raytracing", Bool),
    k("Remove_Bounds", Bool),
    k("Render_Block_Size", Int),
    k("Render_Block_Step", Int),
    k("Render_Console", Bool),
    k("Render_File", Str),
    k("Render_Pattern", Int),
    k("Sampling_Method", Int),
    k("Split_Unions", Bool),
    k("Start_Column", Float),
    k("Start_Row", Float),
    k("Statistic_Console", Bool),
    k("Statistic_File", Str),
    k("Subset_End_Frame", Float),
    k("Subset_Start_Frame", Float),
    k("Test_Abort_Count", Int),
    k("Test_Abort", Bool),
    k("User_Abort_Command", Special),
    k("User_Abort_Return", Special),
    k("Verbose", Bool),
    k("Version", Float),
    k("Video_Mode", Special),
    k("Vista_Buffer", Bool),
    k("Warning_Console", Bool),
    k("Warning_File", Str),
    k("Warning_Level", Int),
    k("Width", Int),
    k("Work_Threads", Int),
];

pub(crate) struct Switch {
    pub command: &'static str,
    /// The attribute the parameter sets (None for switches without one).
    pub attr: Option<&'static str>,
    pub kind: Kind,
    /// The boolean attribute set to on by `+` and off by `-`.
    pub flag: Option<&'static str>,
}

const fn s(
    command: &'static str,
    attr: Option<&'static str>,
    kind: Kind,
    flag: Option<&'static str>,
) -> Switch {
    Switch {
        command,
        attr,
        kind,
        flag,
    }
}

const fn p(command: &'static str, attr: &'static str, kind: Kind) -> Switch {
    s(command, Some(attr), kind, None)
}

const fn b(command: &'static str, flag: &'static str) -> Switch {
    s(command, None, Null, Some(flag))
}

const fn pb(command: &'static str, attr: &'static str, kind: Kind, flag: &'static str) -> Switch {
    s(command, Some(attr), kind, Some(flag))
}

pub(crate) const SWITCHES: &[Switch] = &[
    p("AG", "Antialias_Gamma", Float),
    p("AM", "Sampling_Method", Int),
    // 3.7 only knows `+A0.x`: `+A.3` and `+A1` are "Unknown switch" errors (measured).
    pb("A0", "Antialias_Threshold", Float, "Antialias"),
    b("A", "Antialias"),
    p("BM", "Bounding_Method", Int),
    p("BS", "Render_Block_Size", Int),
    b("B", "Bounding"),
    b("C", "Continue_Trace"),
    pb("D", "Display", Special, "Display"),
    b("D", "Display"),
    p("EC", "End_Column", Float),
    p("EF0", "Subset_End_Frame", Float),
    p("EF", "Subset_End_Frame", Int),
    p("EP", "Preview_End_Size", Int),
    p("ER", "End_Row", Float),
    pb("F", "Output_File_Type", Special, "Output_To_File"),
    b("F", "Output_To_File"),
    pb("GA", "All_File", Str, "All_Console"),
    b("GA", "All_Console"),
    pb("GD", "Debug_File", Str, "Debug_Console"),
    b("GD", "Debug_Console"),
    pb("GF", "Fatal_File", Str, "Fatal_Console"),
    b("GF", "Fatal_Console"),
    p("GI", "Create_Ini", Str),
    b("GP", "Append_File"),
    pb("GR", "Render_File", Str, "Render_Console"),
    b("GR", "Render_Console"),
    pb("GS", "Statistic_File", Str, "Statistic_Console"),
    b("GS", "Statistic_Console"),
    pb("GW", "Warning_File", Str, "Warning_Console"),
    b("GW", "Warning_Console"),
    p("HI", "Include_Header", Str),
    b("HR", "High_Reproducibility"),
    p("H", "Height", Int),
    p("I", "Input_File_Name", Str),
    pb("J", "Jitter_Amount", Float, "Jitter"),
    b("J", "Jitter"),
    b("KC", "Cyclic_Animation"),
    p("KI", "Initial_Clock", Float),
    p("KFF", "Final_Frame", Int),
    p("KFI", "Initial_Frame", Int),
    p("KF", "Final_Clock", Float),
    b("KLA", "Clockless_Animation"),
    p("K", "Clock", Float),
    p("L", "Library_Path", Special),
    pb("MB", "Bounding_Threshold", Int, "Bounding"),
    b("MB", "Bounding"),
    p("MI", "Max_Image_Buffer_Memory", Int),
    p("MV", "Version", Float),
    p("O", "Output_File_Name", Str),
    b("P", "Pause_When_Done"),
    p("Q", "Quality", Int),
    b("RFI", "Radiosity_From_File"),
    b("RFO", "Radiosity_To_File"),
    p("RF", "Radiosity_File_Name", Str),
    p("RS", "Render_Block_Step", Int),
    p("RP", "Render_Pattern", Int),
    b("RTR", "Real_Time_Raytracing"),
    b("RVP", "Radiosity_Vain_Pretrace"),
    p("R", "Antialias_Depth", Int),
    p("SC", "Start_Column", Float),
    p("SF0", "Subset_Start_Frame", Float),
    p("SF", "Subset_Start_Frame", Int),
    p("SP", "Preview_Start_Size", Int),
    p("SR", "Start_Row", Float),
    p("STP", "Frame_Step", Int),
    b("SU", "Split_Unions"),
    pb("TH", "Dither_Method", Special, "Dither"),
    b("TH", "Dither"),
    b("UA", "Output_Alpha"),
    b("UD", "Draw_Vistas"),
    b("UF", "Field_Render"),
    b("UL", "Light_Buffer"),
    b("UO", "Odd_Field"),
    b("UR", "Remove_Bounds"),
    b("UV", "Vista_Buffer"),
    b("V", "Verbose"),
    p("WL", "Warning_Level", Int),
    p("WT", "Work_Threads", Int),
    p("W", "Width", Int),
    pb("X", "Test_Abort_Count", Special, "Test_Abort"),
    b("X", "Test_Abort"),
];

/// The INI keyword, compared without case (`pov_stricmp`).
pub(crate) fn ini_key(key: &str) -> Option<&'static IniKey> {
    INI_KEYS
        .iter()
        .find(|e| e.keyword.eq_ignore_ascii_case(key))
}

/// Arguments the Unix front end takes for itself before option parsing (help, version,
/// benchmark): they end the run without rendering.
pub(crate) const UNIX_ONLY_ARGS: &[&str] = &[
    "--help",
    "-help",
    "-h",
    "-?",
    "--version",
    "-version",
    "--V",
    "--benchmark",
    "-benchmark",
];
